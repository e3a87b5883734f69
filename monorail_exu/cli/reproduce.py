"""``monorail-exu reproduce``: the command line of the study's reproduction (:mod:`monorail_exu.paper`)."""
from __future__ import annotations

import logging


def reproduce_command(args) -> int:
    from monorail_exu.paper.reproduce import log, reproduce

    if not args.quiet:
        log.setLevel(logging.INFO)   # one line per stage on stderr
    rep = reproduce(args.out, quick=args.quick, workers=args.workers)
    print(f"wrote the study's figures and tables to {args.out} ({rep.facts['mode']} mode)")
    return 0


def add_reproduce_parser(subparsers) -> None:
    p = subparsers.add_parser("reproduce", help="the wheel out-of-round study's figures and tables")
    p.add_argument("--quick", action="store_true", help="short runs and the linear path for sweeps (< 3 min)")
    p.add_argument("--out", default="results/paper", help="target folder (default results/paper)")
    p.add_argument("--workers", type=int, help="worker processes for the sweeps (default: all cores)")
    p.add_argument("--quiet", action="store_true", help="no stage messages")
    p.set_defaults(func=reproduce_command)
