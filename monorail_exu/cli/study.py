"""``monorail-exu study STUDY.yaml``: run a parameter study and print a summary."""
from __future__ import annotations

import sys
from pathlib import Path

from monorail_exu.api import study as run_study_api
from monorail_exu.cli.signals import interrupt_status
from monorail_exu.studies.folder import PARTIAL_TABLE, RESOLVED, TABLE, TIMINGS, default_study_out
from monorail_exu.studies.spec import load_study


def add_study_parser(subparsers) -> None:
    """Add ``monorail-exu study STUDY.yaml [--out DIR] [--workers N] [--scheduler ADDRESS] [--quiet]``."""
    p = subparsers.add_parser("study", help="run a parameter study (resumable; parallel on all cores)",
                              description="Run every variant of a study file at every speed. Finished tasks "
                                          "are kept in OUT/tasks: rerun the same command to resume.")
    p.add_argument("study", help="study file (format: monorail-study/1)")
    p.add_argument("--out", help="results folder (default results/<study name>/; reused to resume)")
    p.add_argument("--workers", type=int, metavar="N", help="local worker processes (default: all cores)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="run on an existing Dask cluster, e.g. tcp://scheduler:8786 (needs monorail-exu[dask])")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=study_command)


def study_command(args) -> int:
    """``monorail-exu study``: run a study, print a summary; exit 1 if a task failed."""
    study = load_study(args.study)
    out = Path(args.out) if args.out else default_study_out(study)
    try:
        result = run_study_api(study, out=out, workers=args.workers, scheduler=args.scheduler,
                               progress=not args.quiet)
    except KeyboardInterrupt as exc:
        print(f"interrupted; finished tasks are kept in {out / 'tasks'} and listed in {out / PARTIAL_TABLE} "
              f"(run the same command again to resume)", file=sys.stderr)
        return interrupt_status(exc)
    n = len(result.rows)
    print(f"{study.name}: {n} tasks ({len(study.variants)} variants x {len(study.speeds_kmh)} speeds), "
          f"{result.computed} computed, {result.reused} reused, {len(result.failed)} failed, "
          f"{result.wall_s:.1f} s")
    written = [TABLE, TIMINGS, RESOLVED, "tasks/"] + (["plots/"] if result.plots else [])
    print(f"results written to {result.out} ({', '.join(written)})")
    if result.failed:
        print(f"error: {len(result.failed)} task(s) failed (rerun to retry them):", file=sys.stderr)
        for f in result.failed[:5]:
            print(f"error:   {f['variant']} at {f['speed_kmh']:g} km/h: {f['error'].splitlines()[0]}",
                  file=sys.stderr)
        if len(result.failed) > 5:
            print(f"error:   ... and {len(result.failed) - 5} more (see the error column of study.csv)",
                  file=sys.stderr)
        return 1
    return 0
