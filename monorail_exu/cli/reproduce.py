"""``monorail-exu reproduce``: the command line of the study's reproduction (:mod:`monorail_exu.paper`)."""
from __future__ import annotations

import logging
import sys

from monorail_exu.cli.signals import interrupt_status


def reproduce_command(args) -> int:
    from monorail_exu.paper.reproduce import cache_folder, log, reproduce

    if not args.quiet:
        log.setLevel(logging.INFO)   # one line per stage on stderr
    try:
        rep = reproduce(args.out, quick=args.quick, workers=args.workers, force=args.force)
    except KeyboardInterrupt as exc:
        print(f"interrupted; {args.out} was not written (finished tasks are kept in "
              f"{cache_folder(args.out, args.quick)}: run the same command again to resume)", file=sys.stderr)
        return interrupt_status(exc)
    print(f"wrote the study's figures and tables to {args.out} ({rep.facts['mode']} mode)")
    return 0


def add_reproduce_parser(subparsers) -> None:
    p = subparsers.add_parser("reproduce", help="the wheel out-of-round study's figures and tables")
    p.add_argument("--quick", action="store_true", help="short runs and the linear path for sweeps (< 3 min)")
    p.add_argument("--out", default="results/paper", help="target folder (default results/paper)")
    p.add_argument("--force", action="store_true",
                   help="replace a non-empty target folder (the committed results/paper/ among them)")
    p.add_argument("--workers", type=int, help="worker processes for the sweeps (default: all cores)")
    p.add_argument("--quiet", action="store_true", help="no stage messages")
    p.set_defaults(func=reproduce_command)
