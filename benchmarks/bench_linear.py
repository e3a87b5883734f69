"""Cost per variant: the linear frequency-domain path against the time-domain run.

Usage::

    python benchmarks/bench_linear.py [--case cases/chongqing_oor.yaml] [--speed 60]
                                      [--repeat 50] [--runs 3]

Times ``monorail_exu.linear.path.linear_run_metrics`` (median of ``--repeat`` calls) and
``monorail_exu.simulation.run.simulate_run`` plus ``flat_metrics`` (median of ``--runs``) on the
same case and speed with its default settings, prints both and their ratio (target
>= 100), then profiles the linear path with cProfile: where its time goes, by stage
and by function.
"""
from __future__ import annotations

import argparse
import cProfile
import io
import pstats
import statistics
import time
from pathlib import Path

from monorail_exu.config.case import load_case
from monorail_exu.linear.path import linear_run_metrics
from monorail_exu.simulation.metrics import flat_metrics
from monorail_exu.simulation.run import simulate_run

ROOT = Path(__file__).resolve().parents[1]

#: Stages of the linear path: (label, file suffix, function name) as cProfile names them.
STAGES = (
    ("model build (from_case.model_for_case)", "monorail_exu/model/from_case.py", "model_for_case"),
    ("  of it: tyre linearization (RollingTyreSet.linearization)", "monorail_exu/model/tyres.py", "linearization"),
    ("  of it: tyre Jacobians (RollingTyreSet._jacobians)", "monorail_exu/model/tyres.py", "_jacobians"),
    ("linearize (Exudyn ComputeLinearizedSystem)", "monorail_exu/model/linearize.py", "linearize"),
    ("input matrices (linearize.input_matrices)", "monorail_exu/model/linearize.py", "input_matrices"),
    ("complex modes (scipy.linalg.eig)", "scipy/linalg/_decomp.py", "eig"),
    ("random PSD sweep (path._random_psd)", "monorail_exu/linear/path.py", "_random_psd"),
    ("expected periodogram (path._random_line_ms)", "monorail_exu/linear/path.py", "_random_line_ms"),
    ("lines (path._line_amplitudes)", "monorail_exu/linear/path.py", "_line_amplitudes"),
    ("Sperling E[W] (sperling_expectation)", "monorail_exu/analysis/sperling_expectation.py", "sperling_expectation"),
)


def _time(fn, n: int) -> float:
    times = []
    for _ in range(n):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def _stage_times(stats: pstats.Stats, calls: int) -> list[tuple[str, float]]:
    out = []
    for label, file, name in STAGES:
        total = sum(v[3] for (f, _, fn), v in stats.stats.items() if f.endswith(file) and fn == name)
        out.append((label, total / calls))
    return out


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--case", default=str(ROOT / "cases" / "chongqing_oor.yaml"))
    parser.add_argument("--speed", type=float, default=60.0, help="km/h")
    parser.add_argument("--repeat", type=int, default=50, help="calls of the linear path")
    parser.add_argument("--runs", type=int, default=3, help="time-domain runs")
    args = parser.parse_args(argv)

    case = load_case(args.case)
    v = args.speed
    linear_run_metrics(case, v)                       # warm-up (imports, first Exudyn system)
    t_lin = _time(lambda: linear_run_metrics(case, v), args.repeat)

    def time_domain():
        run = simulate_run(case, v)
        flat_metrics(run.response, run.rolling_circumference_m)

    t_sim = _time(time_domain, args.runs)
    print(f"case {case.name}, {v:g} km/h, {case.run.duration_s:g} s record + {case.run.run_in_s:g} s run-in, "
          f"step {case.solver.step_s:g} s")
    print(f"linear_run_metrics:          {t_lin * 1e3:8.2f} ms per variant (median of {args.repeat})")
    print(f"simulate_run + flat_metrics: {t_sim * 1e3:8.1f} ms per variant (median of {args.runs})")
    print(f"ratio:                       {t_sim / t_lin:8.0f} x (target >= 100 x)")

    profiler = cProfile.Profile()
    profiler.enable()
    for _ in range(args.repeat):
        linear_run_metrics(case, v)
    profiler.disable()
    stats = pstats.Stats(profiler)
    total = sum(v[2] for v in stats.stats.values()) / args.repeat   # internal times add up
    print(f"\nwhere the linear path's time goes (cProfile, {args.repeat} calls, "
          f"{total * 1e3:.2f} ms per call under the profiler):")
    for label, t in _stage_times(stats, args.repeat):
        print(f"  {label:64s} {t * 1e3:7.2f} ms  {100 * t / total:5.1f} %")
    buffer = io.StringIO()
    pstats.Stats(profiler, stream=buffer).sort_stats("tottime").print_stats(12)
    print("\ntop functions by own time:")
    print("\n".join(buffer.getvalue().splitlines()[6:]))


if __name__ == "__main__":
    main()
