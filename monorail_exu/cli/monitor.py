"""``monorail-exu monitor FLEET_DIR --out DIR`` and ``monorail-exu synth-fleet --out FLEET_DIR``.

A thin layer on :func:`monorail_exu.monitoring.run.monitor` and
:func:`monorail_exu.monitoring.synth_fleet.synthesize_fleet` (``docs/monitoring.md``).
"""
from __future__ import annotations

import sys
from pathlib import Path

from monorail_exu.errors import UsageError


def _positive(flag: str):
    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise UsageError(f"{flag}: expected a number (got {text!r})") from None
        if not value > 0 or value == float("inf"):
            raise UsageError(f"{flag}: expected a finite number > 0 (got {text!r})")
        return value
    return parse


def add_monitor_parser(subparsers) -> None:
    """Register ``monitor`` and ``synth-fleet``."""
    p = subparsers.add_parser(
        "monitor", help="watch a fleet's wheels from in-service recordings (incremental, parallel)",
        description="Read every recording below FLEET_DIR (a folder with manifest.yaml at any depth, with train, "
                    "car and recorded_at) and write, per train, car and bogie, the driving tyres' runout history, "
                    "trend and state: DIR/monitor.json, fleet.csv, plots/, report.md. Results are cached per "
                    "recording in DIR/recordings: a rerun analyses only new or changed recordings.")
    p.add_argument("fleet", metavar="FLEET_DIR", help="folder of recordings (monorail-measurement/1)")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder (reused by the next run)")
    p.add_argument("--watch-mm", type=_positive("--watch-mm"), metavar="X",
                   help="watch threshold, mm (default: from ride comfort, see the report)")
    p.add_argument("--alarm-mm", type=_positive("--alarm-mm"), metavar="Y",
                   help="alarm threshold, mm (default: from ride comfort)")
    p.add_argument("--workers", type=int, metavar="N", help="local worker processes (default: all cores)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="analyse on an existing Dask cluster, e.g. tcp://scheduler:8786 (needs monorail-exu[dask])")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=monitor_command)

    s = subparsers.add_parser(
        "synth-fleet", help="make a synthetic fleet folder (trains, recordings over weeks, wheels wearing)",
        description="Simulate a few trains' in-service recordings over weeks with the toolkit's model, each "
                    "bogie's wheels wearing at a given rate, and write them as a fleet folder for "
                    "'monorail-exu monitor'. The truth is written only with --truth, outside the fleet.")
    s.add_argument("--out", required=True, metavar="FLEET_DIR", help="fleet folder to write")
    s.add_argument("--train", action="append", metavar="NAME:CAR[:front=E0/RATE][:rear=E0/RATE]",
                   help="a train (repeatable), e.g. T01:3:front=0.3/0.6 (e0 mm, growth mm per 30 days; a bogie "
                        "not named is round); default three trains")
    s.add_argument("--days", default="0,14,28,42", help="days of the recordings after --start (default 0,14,28,42)")
    s.add_argument("--start", default="2027-03-01T08:00:00+08:00", help="ISO 8601 time of day 0, with time zone")
    s.add_argument("--duration-s", type=float, default=40.0, help="recorded length, s (default 40, at least 20)")
    s.add_argument("--seed", type=int, default=0, help="seed of everything random (default 0)")
    s.add_argument("--truth", metavar="FILE", help="write the truth (YAML) here; never inside the fleet")
    s.add_argument("--force", action="store_true", help="replace a non-empty fleet folder")
    s.add_argument("--quiet", action="store_true", help="no progress bar")
    s.set_defaults(func=synth_fleet_command)


def monitor_command(args) -> int:
    """``monorail-exu monitor``: run the monitor, print a summary; exit 130 when interrupted."""
    from monorail_exu.api import monitor

    if args.workers is not None and args.workers < 1:
        raise UsageError(f"--workers: expected a number >= 1 (got {args.workers})")
    try:
        result = monitor(args.fleet, args.out, watch_mm=args.watch_mm, alarm_mm=args.alarm_mm, workers=args.workers,
                         scheduler=args.scheduler, progress=not args.quiet)
    except KeyboardInterrupt:
        print(f"interrupted; finished recordings are kept in {Path(args.out) / 'recordings'} (run the same "
              f"command again to resume)", file=sys.stderr)
        return 130
    states = {s: sum(1 for w in result.wheels if w["state"] == s) for s in ("alarm", "watch", "ok")}
    print(f"{args.fleet}: {len(result.wheels)} wheel sets ({states['alarm']} alarm, {states['watch']} watch, "
          f"{states['ok']} ok); {result.computed} recordings analysed, {result.reused} from the cache, "
          f"{len(result.skipped)} skipped")
    for w in result.wheels:
        if w["state"] != "ok":
            print(f"  {w['state']}: train {w['train']} car {w['car']} {w['bogie']} bogie, "
                  f"{w['eccentricity_mm']:.2f} mm, alarm expected {w['alarm_expected'] or '-'}")
    for s in result.skipped:
        print(f"skipped: {s['path']}: {s['reason']}", file=sys.stderr)
    print(f"results written to {args.out} (monitor.json, fleet.csv, report.md, plots/)")
    return 1 if result.failed else 0


def _train(text: str) -> dict:
    parts = text.split(":")
    if len(parts) < 2:
        raise UsageError(f"--train {text}: expected NAME:CAR[:front=E0/RATE][:rear=E0/RATE]")
    try:
        car = int(parts[1])
    except ValueError:
        raise UsageError(f"--train {text}: CAR must be a car number (got {parts[1]!r})") from None
    wear = {}
    for item in parts[2:]:
        bogie, eq, value = item.partition("=")
        e0, slash, rate = value.partition("/")
        try:
            if bogie not in ("front", "rear") or not eq or not slash:
                raise ValueError
            wear[bogie] = (float(e0), float(rate))
        except ValueError:
            raise UsageError(f"--train {text}: expected front=E0/RATE or rear=E0/RATE (got {item!r})") from None
    return {"train": parts[0], "car": car, "wear": wear}


def synth_fleet_command(args) -> int:
    """``monorail-exu synth-fleet``: write a synthetic fleet (and its truth)."""
    from monorail_exu.files.plain import write_yaml
    from monorail_exu.files.results import check_file_target
    from monorail_exu.monitoring.synth_fleet import DEFAULT_TRAINS, synthesize_fleet

    trains = [_train(t) for t in args.train] if args.train else list(DEFAULT_TRAINS)
    try:
        days = [float(d) for d in args.days.split(",")]
    except ValueError:
        raise UsageError(f"--days: expected numbers separated by commas (got {args.days!r})") from None
    if args.truth:
        truth_path = Path(args.truth)
        if truth_path.resolve().is_relative_to(Path(args.out).resolve()):
            raise UsageError(f"--truth {args.truth}: inside the fleet folder; write it elsewhere")
        check_file_target(truth_path, args.force)
    truth = synthesize_fleet(args.out, trains, start=args.start, days=days, duration_s=args.duration_s,
                             seed=args.seed, force=args.force, progress=not args.quiet)
    if args.truth:
        write_yaml(args.truth, truth)
    print(f"{len(truth['recordings'])} recordings of {len(trains)} trains written to {args.out}")
    return 0
