"""Real-time factor of the main case, and where the time goes.

Runs ``cases/chongqing_oor.yaml`` at 60 km/h with the default step in one process
and prints: the real-time factor (simulated seconds per wall second of the time
integration; model building excluded, the per-step cost is the same during run-in
and record), the cost per step, and the share of the one Python pre-step call per
step against the solver's own C++ work (measured by a run whose pre-step does nothing).

    python benchmarks/bench_run.py [--repeat 3] [--duration 30]
"""
from __future__ import annotations

import argparse
import cProfile
import pstats
import time
from pathlib import Path

import numpy as np

from monorail_exu.config.case import load_case
from monorail_exu.inputs.excitation import tabulate_inputs
from monorail_exu.model.builder import build_model
from monorail_exu.model.layout import tyre_layout
from monorail_exu.model.solver import SolverSettings
from monorail_exu.simulation.run import simulate_run

CASE = Path(__file__).resolve().parents[1] / "cases" / "chongqing_oor.yaml"


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--duration", type=float, default=30.0)
    args = p.parse_args()
    case = load_case(CASE, {"run.speeds_kmh": [60], "run.duration_s": args.duration})
    step = case.solver.step_s
    best = None
    for _ in range(args.repeat):
        r = simulate_run(case, 60.0)
        if best is None or r.solver_wall_s < best.solver_wall_s:
            best = r
    n_steps = best.simulated_s / step
    print(f"case chongqing_oor, 60 km/h, step {step * 1e3:g} ms, {best.simulated_s:g} s simulated "
          f"(best of {args.repeat})")
    print(f"  real-time factor      {best.real_time_factor:8.1f} x")
    print(f"  cost per step         {best.solver_wall_s / n_steps * 1e6:8.1f} us")

    # the C++ floor: same model, a pre-step that does nothing
    time_grid = np.arange(int(round(best.simulated_s / step)) + 1) * step
    model = build_model(case.vehicle, 60.0, tabulate_inputs(tyre_layout(case.vehicle), 60 / 3.6, time_grid, step))
    model.mbs.SetPreStepUserFunction(lambda mbs, t: True)
    settings = SolverSettings(step, case.solver.spectral_radius)
    start = time.perf_counter()
    import exudyn as exu

    from monorail_exu.model.solver import simulation_settings

    exu.SolveDynamic(model.mbs, simulation_settings(settings, best.simulated_s))
    floor = (time.perf_counter() - start) / n_steps * 1e6
    per_step = best.solver_wall_s / n_steps * 1e6
    print(f"  C++ solver alone      {floor:8.1f} us/step  ({floor / per_step:.0%} of the step)")
    print(f"  Python pre-step       {per_step - floor:8.1f} us/step  ({1 - floor / per_step:.0%} of the step)")

    prof = cProfile.Profile()
    prof.enable()
    simulate_run(case.with_overrides({"run.duration_s": 10.0}), 60.0)
    prof.disable()
    print("\nprofile of one 10 s run (top 8 by own time):")
    pstats.Stats(prof).sort_stats("tottime").print_stats(8)


if __name__ == "__main__":
    main()
