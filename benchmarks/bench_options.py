"""Cost per step of the main case's modelling and solver options against the default, side by side.

Builds ``cases/chongqing_oor.yaml`` at 60 km/h with each option alone and times the time
integration (model building excluded, :func:`bench_curve.cost_per_step`), the default and
every option in turn in each round (the machine may be shared). Prints per option the ratio
of the minima over the rounds and the median of the per-round ratios to the default:

* ``solver.newton_tolerance: 1e-8`` (the default is 1e-6);
* the reservoir air spring (``air_spring.model: reservoir``);
* slip relaxation (0.25 m) on the 12 side tyres, and on all 20 tyres;
* ``phase: track_fixed`` of the out-of-round (more Newton iterations).

    python benchmarks/bench_options.py [--rounds 5] [--duration 10]
"""
from __future__ import annotations

import argparse
import statistics
from pathlib import Path

from bench_curve import cost_per_step  # benchmarks/ is the script's folder, first on sys.path

from monorail_exu.config.case import load_case

CASE = Path(__file__).resolve().parents[1] / "cases" / "chongqing_oor.yaml"
SIDE = {f"overrides.{t}.relaxation_length": 0.25 for t in ("guide_tyre", "stabilizing_tyre")}
OPTIONS = {
    "newton_tolerance 1e-8": {"solver.newton_tolerance": 1e-8},
    "reservoir air spring": {"overrides.air_spring.model": "reservoir"},
    "relaxation, side tyres": SIDE,
    "relaxation, all tyres": {**SIDE, "overrides.driving_tyre.relaxation_length": 0.25},
    "phase track_fixed": {"wheels.out_of_round[0].phase": "track_fixed"},
}


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--rounds", type=int, default=5)
    p.add_argument("--duration", type=float, default=10.0, help="recorded time per run, s")
    args = p.parse_args()
    changes = {"run.speeds_kmh": [60.0], "run.duration_s": args.duration}
    cases = {"default": load_case(CASE, changes)}
    cases.update({name: load_case(CASE, {**changes, **extra}) for name, extra in OPTIONS.items()})
    for case in cases.values():   # warm-up: imports, compiled kernels
        cost_per_step(case, 60.0, 1.0)
    times = {name: [] for name in cases}
    for _ in range(args.rounds):
        for name, case in cases.items():
            times[name].append(cost_per_step(case, 60.0, args.duration))
    base = times["default"]
    print(f"default {1e6 * min(base):8.1f} us/step (median {1e6 * statistics.median(base):.1f})")
    for name in OPTIONS:
        t = times[name]
        pairs = [a / b for a, b in zip(t, base)]
        print(f"{name:24s} {1e6 * min(t):8.1f} us/step: ratio of minima {min(t) / min(base):.3f}, "
              f"median of rounds {statistics.median(pairs):.3f} (range {min(pairs):.2f}-{max(pairs):.2f})")


if __name__ == "__main__":
    main()
