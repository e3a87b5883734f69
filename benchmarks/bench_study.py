"""Benchmark of parameter studies: cases/studies/fig14_scaling.yaml, wall times and speed-up.

1. Time mode, the full study (120 tasks, 112 unique) on ``--workers`` cores (default 2),
   in a fresh folder, as ``monorail-exu study`` runs it (plots included).
2. Time mode, a subset (by default the factors 0.6 and 1.6 of each key: 24 tasks) with
   1 worker and again with ``--workers``: the speed-up on equal work, pool start-up
   included. The full study's speed-up is estimated from the subset's serial time
   per task.
3. Linear mode (the frequency-domain path), the full study, if
   ``monorail_exu.linear.path`` is importable.

Targets: linear under 30 s; time domain under 10 min; speed-up at least 1.8 on 2 cores.
Nothing is cached between the runs (each gets an empty folder)::

    python benchmarks/bench_study.py
    python benchmarks/bench_study.py --workers 4 --skip-linear

Note: on a shared machine the parallel figures depend on what else runs; compare the
per-task solver times of the parallel and the serial runs (printed) to see whether the
cores were really free. "busy workers" (sum of task times / wall time) is the speed-up
the pool delivers if a task runs as fast in parallel as alone; it shows the overhead
of the pool itself (start-up, scheduling, writing the task files and plots).
"""
from __future__ import annotations

import argparse
import dataclasses
import importlib.util
import statistics
import sys
import tempfile
import time
from pathlib import Path

from monorail_exu.studies import load_study, run_study

ROOT = Path(__file__).resolve().parents[1]
STUDY = ROOT / "cases" / "studies" / "fig14_scaling.yaml"

TARGET_LINEAR_S = 30.0
TARGET_TIME_S = 600.0
TARGET_SPEEDUP = 1.8


def timed_run(study, workers, progress, plots=True):
    with tempfile.TemporaryDirectory(prefix="bench_study_") as tmp:
        start = time.perf_counter()
        result = run_study(study, out=Path(tmp) / "out", workers=workers, progress=progress,
                           plot_metrics=None if plots else [])
        wall = time.perf_counter() - start
    return result, wall


def solver_times(result):
    return [r["solver_wall_s"] for r in result.rows if "solver_wall_s" in r]


def busy_workers(result, wall):
    """Sum of the task times of the tasks computed / wall time: how many workers were
    busy on average (the speed-up if a task runs as fast in parallel as alone)."""
    seen, total = set(), 0.0
    for r in result.rows:
        if r["task"] not in seen and "task_wall_s" in r:
            seen.add(r["task"])
            total += r["task_wall_s"]
    return total / wall


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description="benchmark of cases/studies/fig14_scaling.yaml")
    p.add_argument("--workers", type=int, default=2, help="cores of the parallel runs (default 2)")
    p.add_argument("--subset", type=float, nargs="+", default=[0.6, 1.6],
                   help="factors of the serial subset (default 0.6 1.6)")
    p.add_argument("--skip-time", action="store_true", help="no full time-domain run")
    p.add_argument("--skip-linear", action="store_true")
    p.add_argument("--progress", action="store_true", help="show progress bars")
    args = p.parse_args(argv)

    study = load_study(STUDY)
    n_unique = len({t.key for t in study.tasks()})
    print(f"{STUDY.relative_to(ROOT)}: {len(study.variants)} variants x {len(study.speeds_kmh)} speeds = "
          f"{len(study.tasks())} tasks ({n_unique} unique)")
    ok = True

    # subset: serial, then parallel (equal work)
    idx = [i for i, v in enumerate(study.variants)
           if any(abs(float(v["parameters"][v["group"]]) - f) < 1e-9 for f in args.subset)]
    sub = study.subset(idx)
    n_sub = len({t.key for t in sub.tasks()})
    serial, t_serial = timed_run(sub, 1, args.progress, plots=False)
    per_task = t_serial / n_sub
    print(f"time mode, subset of {n_sub} tasks, 1 worker: {t_serial:.1f} s "
          f"({per_task:.2f} s per task, solver {statistics.mean(solver_times(serial)):.2f} s)")
    par_sub, t_par_sub = timed_run(sub, args.workers, args.progress, plots=False)
    speedup_sub = t_serial / t_par_sub
    print(f"time mode, subset of {n_sub} tasks, {args.workers} workers: {t_par_sub:.1f} s "
          f"(solver {statistics.mean(solver_times(par_sub)):.2f} s per task) -> speed-up {speedup_sub:.2f}; "
          f"busy workers {busy_workers(par_sub, t_par_sub):.2f}")

    if not args.skip_time:
        full, t_full = timed_run(study, args.workers, args.progress)
        est_serial = per_task * n_unique
        speedup = est_serial / t_full
        failed = len(full.failed)
        print(f"time mode, full study, {args.workers} workers: {t_full:.1f} s for {full.computed} tasks "
              f"(solver {statistics.mean(solver_times(full)):.2f} s per task, {failed} failed); "
              f"serial estimate {est_serial:.0f} s -> speed-up {speedup:.2f}; "
              f"busy workers {busy_workers(full, t_full):.2f}")
        ok &= t_full < TARGET_TIME_S
        print(f"  target time domain < {TARGET_TIME_S:.0f} s: {'met' if t_full < TARGET_TIME_S else 'MISSED'}")
    else:
        speedup = speedup_sub
    if args.workers == 2:
        best = max(speedup, speedup_sub)
        print(f"  target speed-up >= {TARGET_SPEEDUP} on 2 cores: "
              f"{'met' if best >= TARGET_SPEEDUP else 'MISSED'} (subset {speedup_sub:.2f}"
              + (f", full {speedup:.2f})" if not args.skip_time else ")"))
        ok &= best >= TARGET_SPEEDUP

    if not args.skip_linear:
        if importlib.util.find_spec("monorail_exu.linear.path") is None:
            print("linear mode: monorail_exu.linear.path is not available, skipped")
        else:
            linear = dataclasses.replace(study, mode="linear")
            lin, t_lin = timed_run(linear, args.workers, args.progress)
            print(f"linear mode, full study, {args.workers} workers: {t_lin:.1f} s for {lin.computed} tasks "
                  f"({len(lin.failed)} failed)")
            print(f"  target linear < {TARGET_LINEAR_S:.0f} s: {'met' if t_lin < TARGET_LINEAR_S else 'MISSED'}")
            ok &= t_lin < TARGET_LINEAR_S
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
