"""Cost per variant: the linear frequency-domain path against the time-domain run, as a ratio.

Usage::

    python benchmarks/bench_linear.py [--case cases/chongqing_oor.yaml] [--speed 60]
                                      [--repeat 50] [--runs 3] [--json out.json]
                                      [--baseline DIR] [--rounds 5]

Times ``monorail_exu.linear.path.linear_run_metrics`` (median of ``--repeat`` calls) and
``monorail_exu.simulation.run.simulate_run`` plus ``flat_metrics`` (median of ``--runs``) on the
same case and speed with its default settings, prints both and their ratio (target
>= 100), then profiles the linear path with cProfile: where its time goes, by stage
and by function. ``--json`` writes ``{"linear_ms", "time_ms", "ratio"}``. Absolute figures
move by a factor of several between machines: quote the ratios.

``--baseline DIR`` also times the linear path of another copy of the toolkit (e.g. the
0.1.0 code: ``git archive 3feaccd | tar -x -C /tmp/v010``) on its own copy of the case file
(the same path under DIR: an older toolkit may not know a newer key), ``--rounds`` times,
each round one process per copy after a warm-up call there, this copy and the baseline
alternating; prints the speed-up (min and median per call, and per round the ratio of the two
processes' medians with its median over the rounds: the figure least moved by other load on a
shared machine) and the largest relative difference of any metric above 1e-9.
"""
from __future__ import annotations

import argparse
import cProfile
import io
import json
import os
import pstats
import statistics
import subprocess
import sys
import tempfile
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
    ("  of it: Exudyn system (builder.build_model)", "monorail_exu/model/builder.py", "build_model"),
    ("  of it: tyre stiffness and damping (RollingTyreSet.linearization)", "monorail_exu/model/tyres.py",
     "linearization"),
    ("  of it: tyre kinematics (RollingTyreSet._jacobians)", "monorail_exu/model/tyres.py", "_jacobians"),
    ("linearize (Exudyn ComputeLinearizedSystem)", "monorail_exu/model/linearize.py", "linearize"),
    ("input matrices (linearize.input_matrices)", "monorail_exu/model/linearize.py", "input_matrices"),
    ("  of it: tyre input Jacobians (tyre_jacobians.input_jacobians)", "monorail_exu/model/tyre_jacobians.py",
     "input_jacobians"),
    ("complex modes (scipy.linalg.eig)", "scipy/linalg/_decomp.py", "eig"),
    ("random PSD sweep (path._random_psd)", "monorail_exu/linear/path.py", "_random_psd"),
    ("expected periodogram (path._random_line_ms)", "monorail_exu/linear/path.py", "_random_line_ms"),
    ("lines (path._line_amplitudes)", "monorail_exu/linear/path.py", "_line_amplitudes"),
    ("Sperling E[W] (sperling_expectation)", "monorail_exu/analysis/sperling_expectation.py", "sperling_expectation"),
)


# the linear path of a copy of the toolkit (0.1.0 or today's package layout): per-call times and metrics
TIME_ONE = """
import json, sys, time
try:
    from monorail_exu.config.case import load_case
    from monorail_exu.linear.path import linear_run_metrics
except ImportError:
    from monorail_exu.case import load_case
    from monorail_exu.frequency import linear_run_metrics
case = load_case({case!r})
metrics = linear_run_metrics(case, {speed})   # the first call pays one-off costs (imports, first system)
times = []
for _ in range({repeat}):
    t0 = time.perf_counter()
    linear_run_metrics(case, {speed})
    times.append(time.perf_counter() - t0)
json.dump({{"times": times, "metrics": {{k: v for k, v in metrics.items() if isinstance(v, (int, float))}}}},
          open(sys.argv[1], "w"))
"""


def time_copy(folder: Path, case: str, speed: float, repeat: int) -> dict:
    """Per-call times (s) and metrics of the linear path of a copy of the toolkit, in its own process."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "times.json"
        env = {**os.environ, "PYTHONPATH": str(folder), "MPLBACKEND": "Agg"}
        code = TIME_ONE.format(case=case, speed=speed, repeat=repeat)
        subprocess.run([sys.executable, "-c", code, str(out)], cwd=folder, env=env, check=True)
        return json.loads(out.read_text())


def largest_relative_difference(ours: dict, theirs: dict, floor: float = 1e-9) -> tuple[float, str]:
    """Largest |difference| / |baseline| over the metrics both copies give with |baseline| > floor."""
    worst, key = 0.0, ""
    for name, value in theirs.items():
        if name in ours and abs(value) > floor:
            r = abs(ours[name] - value) / abs(value)
            if r > worst:
                worst, key = r, name
    return worst, key


def compare_with(baseline: Path, case: str, speed: float, repeat: int, rounds: int) -> dict:
    """Linear-path cost of this copy against a baseline copy, alternating processes."""
    ours, theirs, per_round = [], [], []
    for _ in range(rounds):
        a = time_copy(ROOT, case, speed, repeat)
        b = time_copy(baseline, case, speed, repeat)
        ours += a["times"]
        theirs += b["times"]
        per_round.append(statistics.median(b["times"]) / statistics.median(a["times"]))
    ours, theirs = (min(ours), statistics.median(ours)), (min(theirs), statistics.median(theirs))
    difference, key = largest_relative_difference(a["metrics"], b["metrics"])
    return {"ours_ms": [1e3 * ours[0], 1e3 * ours[1]], "baseline_ms": [1e3 * theirs[0], 1e3 * theirs[1]],
            "speed_up_min": theirs[0] / ours[0], "speed_up_median": theirs[1] / ours[1],
            "speed_up_per_round": per_round, "speed_up_median_of_rounds": statistics.median(per_round),
            "largest_metric_difference": difference, "metric": key}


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
    parser.add_argument("--json", type=Path, help="write linear_ms, time_ms, ratio here")
    parser.add_argument("--baseline", type=Path, help="another copy of the toolkit to compare the linear path with")
    parser.add_argument("--rounds", type=int, default=5, help="alternating process pairs with --baseline")
    parser.add_argument("--no-profile", action="store_true", help="skip the cProfile breakdown")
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
    result = {"linear_ms": t_lin * 1e3, "time_ms": t_sim * 1e3, "ratio": t_sim / t_lin}
    if args.baseline is not None:
        case_path = Path(args.case).resolve().relative_to(ROOT)
        c = compare_with(args.baseline.resolve(), str(case_path), v, args.repeat, args.rounds)
        print(f"\nagainst {args.baseline} (separate processes, alternating, {args.rounds} x {args.repeat} calls each):")
        print(f"  linear_run_metrics  {c['ours_ms'][0]:7.2f} ms here, {c['baseline_ms'][0]:.2f} ms there (min); "
              f"medians {c['ours_ms'][1]:.2f}, {c['baseline_ms'][1]:.2f}")
        print(f"  speed-up            {c['speed_up_min']:7.2f} x min, {c['speed_up_median']:.2f} x medians")
        print(f"  per round (median / median): {', '.join(f'{r:.2f}' for r in c['speed_up_per_round'])}; "
              f"median {c['speed_up_median_of_rounds']:.2f} x (target >= 2)")
        print(f"  results             largest relative metric difference {c['largest_metric_difference']:.1e} "
              f"({c['metric'] or 'none'})")
        result["baseline"] = c
    if args.json is not None:
        args.json.write_text(json.dumps(result, indent=2) + "\n")
    if args.no_profile:
        return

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
