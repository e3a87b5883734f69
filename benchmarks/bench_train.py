"""Cost per step and memory of a train of N cars against one car, side by side.

Builds ``cases/chongqing_train6.yaml`` (class-6 track, 6 mm out-of-round on car 3) with ``train.cars``
set to each N asked for and without a train (one car), at one speed, and times the time integration
alone (model building excluded), alternating the variants (the machine may be shared). Prints the
cost per step of each (minimum over the repetitions, medians too) and its ratio to one car; the
target is at most 6.6 times one car for 6 cars. With ``--memory`` it also runs each variant's whole
``run`` (no plots) in a fresh process and prints its peak resident memory and the growth per car
(a least-squares line through the peaks against N).

    python benchmarks/bench_train.py [--cars 1 3 6] [--repeat 5] [--duration 20] [--speed 60] [--memory]
"""
from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
from pathlib import Path

import numpy as np

from monorail_exu.config.case import load_case
from monorail_exu.model.from_case import model_for_case
from monorail_exu.model.solver import SolverSettings, solve

CASE = Path(__file__).resolve().parents[1] / "cases" / "chongqing_train6.yaml"

CHILD = """
import resource, sys, tempfile, pathlib
from monorail_exu.config.case import load_case
from monorail_exu.simulation.run import run_case
cars, duration, speed = int(sys.argv[1]), float(sys.argv[2]), float(sys.argv[3])
changes = {"run.speeds_kmh": [speed], "run.duration_s": duration, "output.plots": False}
case = load_case(sys.argv[4], changes)
if cars == 0:
    case = case.with_overrides({"train": None, "wheels.out_of_round": []})
else:
    case = case.with_overrides({"train.cars": cars, "wheels.out_of_round": []})
run_case(case, out=pathlib.Path(tempfile.mkdtemp()) / "out", progress=False)
print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024)
"""


def variant(cars: int):
    """The benchmark's case with ``cars`` cars (0: without a train section, the single car). The
    out-of-round is dropped so that every variant runs the same physics."""
    base = load_case(CASE, {"wheels.out_of_round": []})
    if cars == 0:
        return base.with_overrides({"train": None})
    return base.with_overrides({"train.cars": cars})


def cost_per_step(case, speed_kmh: float, duration: float) -> float:
    """Wall seconds per step of the time integration of one run."""
    sol = case.solver
    settings = SolverSettings(sol.step_s, sol.spectral_radius, sol.newton, sol.newton_tolerance)
    model = model_for_case(case, speed_kmh, duration_s=duration)
    solution = solve(model, settings, duration)
    return solution.wall_s / round(duration / sol.step_s)


def peak_bytes(cars: int, duration: float, speed: float) -> int:
    """Peak resident memory of one ``run`` with ``cars`` cars (0: one car, no train), bytes."""
    env = {**os.environ, "PYTHONPATH": str(CASE.parents[1])}
    done = subprocess.run([sys.executable, "-c", CHILD, str(cars), str(duration), str(speed), str(CASE)],
                          capture_output=True, text=True, check=True, env=env)
    return int(done.stdout.split()[-1])


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--cars", type=int, nargs="+", default=[1, 3, 6], help="train lengths to time")
    p.add_argument("--repeat", type=int, default=5)
    p.add_argument("--duration", type=float, default=20.0, help="simulated time per run, s")
    p.add_argument("--speed", type=float, default=60.0, help="km/h")
    p.add_argument("--memory", action="store_true", help="also measure each variant's peak memory")
    args = p.parse_args()
    names = ["one car"] + [f"{n} cars" for n in args.cars]
    cases = {"one car": variant(0), **{f"{n} cars": variant(n) for n in args.cars}}
    times = {name: [] for name in names}
    cost_per_step(cases[names[-1]], args.speed, 1.0)   # warm-up (imports, compiled kernel)
    print(f"machine load (1 min) before: {os.getloadavg()[0]:.2f}")
    for _ in range(args.repeat):
        for name in names:
            times[name].append(cost_per_step(cases[name], args.speed, args.duration))
    print(f"machine load (1 min) after: {os.getloadavg()[0]:.2f}")
    one, one_median = min(times["one car"]), statistics.median(times["one car"])
    for name in names:
        t = times[name]
        print(f"{name:8s} {1e6 * min(t):8.1f} us/step (median {1e6 * statistics.median(t):.1f}); "
              f"/ one car {min(t) / one:.2f} (median ratio {statistics.median(t) / one_median:.2f})")
    if 6 in args.cars:
        print(f"6 cars / one car: {min(times['6 cars']) / one:.2f} per step (target <= 6.6)")
    if args.memory:
        peaks = {n: peak_bytes(n, args.duration, args.speed) for n in [0, *args.cars]}
        for n, b in peaks.items():
            print(f"peak memory, {'one car' if n == 0 else f'{n} cars'}: {b / 2**20:.1f} MiB")
        ns = np.array(args.cars, dtype=float)
        slope, base = np.polyfit(ns, [peaks[n] for n in args.cars], 1)
        print(f"peak memory ~ {base / 2**20:.1f} MiB + {slope / 2**20:.2f} MiB per car ({args.duration:g} s record)")


if __name__ == "__main__":
    main()
