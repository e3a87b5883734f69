"""Command line: ``monorail-exu run | modes | validate | import | ...``; a thin layer on the orchestrators.

Bad input (any :class:`~monorail_exu.errors.MonorailError`) is reported as one line
per problem (file and key path) with exit status 2 and no traceback (``--debug``
shows it), and so is an operating-system error (a full disk, a read-only folder);
a run whose time integration fails (:class:`~monorail_exu.errors.SolverError`)
exits with status 1; Ctrl-C (KeyboardInterrupt) exits with status 130 and one line
``interrupted; ...``, having written nothing, and SIGTERM likewise with status 143
(:mod:`monorail_exu.cli.signals`). Warnings the toolkit logs (logger ``monorail_exu``, WARNING
and above) are shown as one line each on stderr: ``warning: ...``.
"""
from __future__ import annotations

import argparse
import json
import logging
import sys

from monorail_exu.cli.signals import interrupt_status, terminate_as_interrupt
from monorail_exu.errors import MonorailError, SolverError, UsageError

log = logging.getLogger("monorail_exu")


class _StderrLines(logging.Handler):
    """Log records as ``level: message``, one line each, on the current ``sys.stderr``.

    Shown: WARNING and above; everything with ``debug``; and the records of a logger
    a command has given a level of its own (``reproduce`` sets its logger to INFO to
    report its stages).
    """

    def __init__(self, debug: bool):
        super().__init__()
        self.debug = debug

    def filter(self, record: logging.LogRecord) -> bool:
        if self.debug or record.levelno >= logging.WARNING:
            return True
        own = logging.getLogger(record.name).level
        return own != logging.NOTSET and record.levelno >= own

    def emit(self, record: logging.LogRecord) -> None:
        try:
            message = "; ".join(line for line in record.getMessage().splitlines() if line.strip())
            where = f"{record.name}: " if self.debug else ""
            sys.stderr.write(f"{record.levelname.lower()}: {where}{message}\n")
        except Exception:
            self.handleError(record)


def show_toolkit_log(debug: bool = False) -> None:
    """Show the toolkit's log records on stderr, one line each.

    WARNING and above; everything with ``debug``; and the records of a toolkit logger
    a command sets to a level of its own (e.g. INFO for its stages).
    """
    for handler in [h for h in log.handlers if isinstance(h, _StderrLines)]:
        log.removeHandler(handler)
    log.addHandler(_StderrLines(debug))
    if debug:
        log.setLevel(logging.DEBUG)


def _case(args):
    from monorail_exu.config.case import load_case, parse_set

    return load_case(args.case, parse_set(getattr(args, "set", None) or []))


def cmd_run(args) -> int:
    """``monorail-exu run``: :func:`monorail_exu.api.run` into the results folder; per speed one line
    of the run and one of its comfort indices with their grade words."""
    from monorail_exu.api import index_text, key_indices, run
    from monorail_exu.simulation.run import default_out

    case = _case(args)
    result = run(case, out=args.out or default_out(case), force=args.force, progress=not args.quiet)
    for r in result.runs:
        m = result.metrics["runs"][r.name]
        lift = f", tyre lift-off {max(r.liftoff_s.values()):.2f} s" if r.liftoff_s else ""
        speed = (f"speed profile {m['speed_min_kmh']:g}-{m['speed_max_kmh']:g} km/h (mean {r.response.speed_kmh:.4g})"
                 if m.get("speed_profile") else f"{r.response.speed_kmh:g} km/h")
        print(f"{speed}: real-time factor {r.real_time_factor:.1f}, "
              f"rolling circumference {r.rolling_circumference_m:.4f} m" + lift)
        indices = "; ".join(index_text(*k) for k in key_indices(m))
        if indices:
            print(f"  {indices}")
    print(f"results written to {result.out}")
    return 0


def cmd_modes(args) -> int:
    from monorail_exu.linear.modes import case_modes

    case = _case(args)
    speed = args.speed if args.speed is not None else (case.run.speeds_kmh or [case.run.speed_profile[0][1]])[0]
    lo, hi = case.vehicle.speed_range_kmh
    if not lo <= speed <= hi:
        raise UsageError(f"--speed: {speed:g} km/h is outside the vehicle's range {lo:g}-{hi:g} km/h")
    if args.plot and case.train is not None:
        raise UsageError(f"--plot: the mode drawings are of one car; a train's modes ({case.source}: train) are "
                         "listed (and given with --json), not drawn")
    found = case_modes(case, speed)
    if args.plot:
        _plot_modes(case, speed, found, args.plot)
    if args.json:
        print(json.dumps({"speed_kmh": float(speed), "modes": [m.as_dict() for m in found]}))
    else:
        print(f"modes of {case.vehicle.name} at {speed:g} km/h (undamped natural frequency, damping ratio)")
        for m in found:
            print(f"  {m.label:<24s} {m.frequency_hz:8.3f} Hz   {m.damping_ratio:6.3f}")
    return 0


def _plot_modes(case, speed: float, found, folder: str) -> None:
    """``modes --plot DIR``: one PNG per mode, ``mode_<k>_<label>.png`` (DIR created if missing)."""
    from pathlib import Path

    from monorail_exu.files.atomic import save_figure
    from monorail_exu.linear.mode_plots import plot_mode
    from monorail_exu.linear.modes import case_linear_model

    labels = case_linear_model(case, speed).labels
    out = Path(folder)
    out.mkdir(parents=True, exist_ok=True)
    for k, mode in enumerate(found, start=1):
        save_figure(plot_mode(mode, labels, case.vehicle), out / f"mode_{k:02d}_{mode.label}.png", dpi=110)


def cmd_validate(args) -> int:
    from monorail_exu.cli.validate import validate_file

    kind = validate_file(args.file)
    print(f"{args.file}: valid {kind}")
    return 0


def cmd_schema(args) -> int:
    from monorail_exu.config.case import CaseModel
    from monorail_exu.config.vehicle import Vehicle

    models = {"case": CaseModel, "vehicle": Vehicle}
    print(json.dumps(models[args.kind].model_json_schema(by_alias=True), indent=2))
    return 0


class _VersionAction(argparse.Action):
    """``--version``: print :func:`~monorail_exu.files.provenance.version_text` and exit 0."""

    def __init__(self, option_strings, dest=argparse.SUPPRESS, default=argparse.SUPPRESS, help=None):
        super().__init__(option_strings, dest=dest, default=default, nargs=0, help=help)

    def __call__(self, parser, namespace, values, option_string=None):
        from monorail_exu.files.provenance import version_text

        print(version_text())
        parser.exit()


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="monorail-exu", description="Straddle-type monorail vehicle dynamics on Exudyn")
    p.add_argument("--debug", action="store_true", help="show tracebacks and debug logging")
    p.add_argument("--version", action=_VersionAction, help="show the versions of the toolkit, Exudyn and numba")
    sub = p.add_subparsers(dest="command", required=True)

    r = sub.add_parser("run", help="simulate a case file and write its results folder")
    r.add_argument("case", help="case file (format: monorail-case/1)")
    r.add_argument("--out", help="results folder (default results/<case name>/)")
    r.add_argument("--set", action="append", metavar="KEY=VALUE",
                   help="change a case key, e.g. run.speeds_kmh=[60] or scale.car_body.mass=1.5")
    r.add_argument("--force", action="store_true", help="replace a non-empty results folder")
    r.add_argument("--quiet", action="store_true", help="no progress bar")
    r.set_defaults(func=cmd_run)

    m = sub.add_parser("modes", help="modes of the vehicle linearized about static equilibrium")
    m.add_argument("case")
    m.add_argument("--speed", type=float, help="speed in km/h (default: the case's first speed)")
    m.add_argument("--json", action="store_true", help="print only JSON on stdout")
    m.add_argument("--plot", metavar="DIR", help="draw each mode's shape into DIR/mode_<k>_<label>.png")
    m.add_argument("--set", action="append", metavar="KEY=VALUE")
    m.set_defaults(func=cmd_modes)

    v = sub.add_parser("validate", help="check any file the project reads (dispatched on format:)")
    v.add_argument("file")
    v.set_defaults(func=cmd_validate)

    sc = sub.add_parser("schema", help="print the JSON Schema of a file kind (for editors that validate YAML)")
    sc.add_argument("kind", choices=["case", "vehicle"])
    sc.set_defaults(func=cmd_schema)

    from monorail_exu.cli.diagnose import add_diagnose_parser
    from monorail_exu.cli.import_cmd import add_import_parser
    from monorail_exu.cli.monitor import add_monitor_parser
    from monorail_exu.cli.reproduce import add_reproduce_parser
    from monorail_exu.cli.study import add_study_parser
    from monorail_exu.cli.synth import add_synth_parser

    add_study_parser(sub)
    add_diagnose_parser(sub)
    add_reproduce_parser(sub)
    add_synth_parser(sub)
    add_import_parser(sub)
    add_monitor_parser(sub)
    return p


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    show_toolkit_log(args.debug)
    try:
        with terminate_as_interrupt():
            return args.func(args)
    except SolverError as exc:
        if args.debug:
            raise
        print(f"error: {exc}", file=sys.stderr)
        return 1
    except MonorailError as exc:
        if args.debug:
            raise
        for line in str(exc).splitlines():
            print(f"error: {line}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as exc:
        print("interrupted; nothing was written", file=sys.stderr)
        return interrupt_status(exc)
    except OSError as exc:   # one the toolkit did not name itself: still one line, no traceback
        if args.debug:
            raise
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"error: {where}{exc.strerror or exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
