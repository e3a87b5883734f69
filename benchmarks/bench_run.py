"""Cost per step of the main case against its replay floor, as ratios measured in one run.

Runs ``cases/chongqing_oor.yaml`` at 60 km/h with the default step and prints:

* the cost per step of the time integration (model building excluded);
* the replay floor: the same model and motion with the tyre force vectors recorded in a
  first run fed back step by step (one ``SetObjectParameter`` a step, no contact law),
  i.e. what the solver and the pre-step's call overhead cost on their own;
* their ratio (the share of the tyre work on top of the floor), and the real-time factor
  (simulated seconds per wall second of the time integration).

Step runs and replay runs alternate (the machine may be shared); the figures are the
minimum over the repetitions, the medians are printed too. Absolute figures move by a
factor of several between machines: quote the ratios.

``--baseline DIR`` also runs the same case from another copy of the toolkit (e.g. a git
worktree of an older commit: ``git worktree add /tmp/v010 3feaccd``), each run in its own
process (after a warm-up run there) alternating with a run of this copy, and prints the ratio of the real-time factors
and the largest difference of any acceleration channel relative to its rms.

    python benchmarks/bench_run.py [--repeat 5] [--duration 10] [--json out.json] [--baseline DIR]
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from monorail_exu.config.case import load_case
from monorail_exu.model.from_case import model_for_case
from monorail_exu.model.solver import SolverSettings, solve
from monorail_exu.simulation.run import TAIL_S, simulate_run

ROOT = Path(__file__).resolve().parents[1]
CASE_NAME = "chongqing_oor.yaml"
SPEED_KMH = 60.0

# a run of a copy of the toolkit (old or new package layout) after a warm-up run, channels to an npz file
RUN_ONE = """
import sys, numpy as np
try:
    from monorail_exu.simulation.run import simulate_run
    from monorail_exu.config.case import load_case
except ImportError:
    from monorail_exu.run import simulate_run
    from monorail_exu.case import load_case
case = load_case("cases/{case}", {{"run.speeds_kmh": [{speed}], "run.duration_s": {duration}}})
simulate_run(case, {speed})   # the first run in a process pays one-off costs (numba's cache, imports)
r = simulate_run(case, {speed})
np.savez(sys.argv[1], rtf=r.real_time_factor, **r.response.channels)
"""


def timed_solve(case, settings, end_time, pre_step=None):
    """Build the case's model, optionally replace its pre-step, integrate; returns (model, solution)."""
    model = model_for_case(case, SPEED_KMH, duration_s=end_time)
    if pre_step is not None:
        model.mbs.SetPreStepUserFunction(pre_step(model))
    return model, solve(model, settings, end_time)


def recording(forces, step):
    """The model's own pre-step, keeping each step's tyre force vector."""
    def make(model):
        def pre_step(mbs, t):
            ok = model.pre_step(mbs, t)
            forces[int(np.rint(t / step))] = model.force_vector.copy()
            return ok
        return pre_step
    return make


def replay(forces, step):
    """A pre-step that sets the recorded force vector and nothing else."""
    def make(model):
        set_parameter, obj = model.mbs.SetObjectParameter, model.tyre_object

        def pre_step(mbs, t):
            set_parameter(obj, "forceVector", forces[int(np.rint(t / step))])
            model.last_time = t
            return True
        return pre_step
    return make


def largest_difference(ours: dict, theirs: dict) -> float:
    """Largest |difference| of any channel relative to that channel's rms."""
    worst = 0.0
    for name, a in ours.items():
        rms = float(np.sqrt(np.mean(a ** 2)))
        if rms > 0:
            worst = max(worst, float(np.max(np.abs(a - theirs[name]))) / rms)
    return worst


def run_copy(folder: Path, duration: float) -> tuple[float, dict]:
    """A run of a copy of the toolkit in its own process, after a warm-up run: (real-time factor, channels)."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "run.npz"
        env = {**os.environ, "PYTHONPATH": str(folder), "MPLBACKEND": "Agg"}
        code = RUN_ONE.format(case=CASE_NAME, speed=SPEED_KMH, duration=duration)
        subprocess.run([sys.executable, "-c", code, str(out)], cwd=folder, env=env, check=True)
        data = np.load(out)
        return float(data["rtf"]), {k: data[k] for k in data.files if k != "rtf"}


def compare_with(baseline: Path, repeat: int, duration: float) -> dict:
    """Real-time factors of this copy and a baseline copy, alternating runs."""
    ours, theirs = [], []
    difference = None
    for _ in range(repeat):
        rtf, channels = run_copy(ROOT, duration)
        ours.append(rtf)
        rtf_b, channels_b = run_copy(baseline, duration)
        theirs.append(rtf_b)
        difference = largest_difference(channels_b, channels)
    return {"ours": ours, "baseline": theirs, "difference": difference}


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--repeat", type=int, default=5)
    p.add_argument("--duration", type=float, default=10.0, help="recorded duration, s (plus run-in and tail)")
    p.add_argument("--json", type=Path, help="write step_us, floor_us, ratio, real_time_factor here")
    p.add_argument("--baseline", type=Path, help="another copy of the toolkit to compare the real-time factor with")
    args = p.parse_args()
    case = load_case(ROOT / "cases" / CASE_NAME, {"run.speeds_kmh": [SPEED_KMH], "run.duration_s": args.duration})
    sol = case.solver
    settings = SolverSettings(sol.step_s, sol.spectral_radius, sol.newton, sol.newton_tolerance)
    end_time = int(round((case.run.run_in_s + args.duration + TAIL_S) / sol.step_s)) * sol.step_s
    n_steps = end_time / sol.step_s

    simulate_run(case, SPEED_KMH)   # the kernel compiled (or loaded from numba's cache) before timing
    forces = {}
    _, recorded = timed_solve(case, settings, end_time, recording(forces, sol.step_s))
    table = np.zeros((int(round(n_steps)) + 1, len(next(iter(forces.values())))))
    for i, f in forces.items():
        table[i] = f
    steps, floors = [], []
    for _ in range(args.repeat):
        steps.append(timed_solve(case, settings, end_time)[1].wall_s / n_steps * 1e6)
        _, replayed = timed_solve(case, settings, end_time, replay(table, sol.step_s))
        floors.append(replayed.wall_s / n_steps * 1e6)
    same = largest_difference(recorded.accelerations, replayed.accelerations)
    step_us, floor_us = min(steps), min(floors)
    result = {"step_us": step_us, "floor_us": floor_us, "ratio": step_us / floor_us,
              "real_time_factor": sol.step_s / (step_us * 1e-6)}
    print(f"case chongqing_oor, {SPEED_KMH:g} km/h, step {sol.step_s * 1e3:g} ms, {end_time:g} s simulated, "
          f"{args.repeat} runs each, alternating")
    print(f"  cost per step     {step_us:8.1f} us   (median {np.median(steps):.1f})")
    print(f"  replay floor      {floor_us:8.1f} us   (median {np.median(floors):.1f}; "
          f"same motion to {same:.1e} of the rms)")
    print(f"  step / floor      {result['ratio']:8.2f}     (medians {np.median(steps) / np.median(floors):.2f})")
    print(f"  real-time factor  {result['real_time_factor']:8.1f} x")
    if args.baseline is not None:
        c = compare_with(args.baseline.resolve(), args.repeat, args.duration)
        ours, theirs = np.array(c["ours"]), np.array(c["baseline"])
        print(f"\nagainst {args.baseline} (separate processes, alternating, {args.repeat} runs each):")
        print(f"  real-time factor  {ours.max():8.1f} x here, {theirs.max():.1f} x there (best); "
              f"medians {np.median(ours):.1f}, {np.median(theirs):.1f}")
        speed_up = ours.max() / theirs.max()
        print(f"  speed-up          {speed_up:8.2f} x best, {np.median(ours) / np.median(theirs):.2f} x medians, "
              f"{np.min(ours / theirs):.2f} x worst pair")
        print(f"  results           largest channel difference {c['difference']:.1e} of its rms")
        result["baseline"] = {"real_time_factor": float(theirs.max()), "speed_up": float(speed_up),
                              "largest_difference_of_rms": c["difference"]}
    if args.json is not None:
        args.json.write_text(json.dumps(result, indent=2) + "\n")


if __name__ == "__main__":
    main()
