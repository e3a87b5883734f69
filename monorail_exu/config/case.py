"""Case files (``format: monorail-case/1``): what is simulated, how, and what is recorded.

Sections: ``vehicle`` and ``overrides`` / ``scale`` (the model), ``track`` and
``wheels`` (the excitation), ``run`` (speeds and record lengths), ``solver`` (how it
is integrated) and ``output`` (what is written). Every key, its unit and its default
is in the case-file reference (:mod:`monorail_exu.config.reference`, written from the
models of :mod:`monorail_exu.config.case_schema`); unknown keys are refused with a did-you-mean suggestion.
"""
from __future__ import annotations

import copy
import logging
import re
from pathlib import Path
from typing import Any

from monorail_exu.config.case_schema import (  # noqa: F401  (re-exported: the section models' old home)
    MAX_SAMPLE_RATE_HZ,
    BeamSpanSection,
    CaseModel,
    LocalDefect,
    OutputSection,
    RouteSegment,
    RunSection,
    ShakerSection,
    SolverSection,
    SpanHarmonic,
    TrackSection,
    WheelDefect,
    WheelsSection,
)
from monorail_exu.config.guideway import guideway_problems, guideway_run_bytes
from monorail_exu.config.keys import check_model_key, list_syntax, parse_key, set_key
from monorail_exu.config.plausibility import case_slips
from monorail_exu.config.schema import YamlProblem, parse_bounded_yaml, read_yaml, validate_model
from monorail_exu.config.vehicle import Vehicle, load_vehicle, resolve_vehicle_source, vehicle_label
from monorail_exu.errors import CaseError, UsageError

log = logging.getLogger(__name__)

CASE_FORMAT = "monorail-case/1"
#: Memory one speed of a run may take, bytes.
MEMORY_BUDGET_BYTES = 4 * 2**30
#: Peak memory per solver step of one speed, bytes: sensor histories, tyre forces and
#: tabulated inputs, and per output sample: the resampled accelerations, the tyre forces
#: and their components on the output grid, the written tables (benchmarks/bench_memory.py,
#: peak resident memory of ``run`` over record lengths and output rates: 2.34 kB a step
#: and 1.07 kB a sample fitted, single points up to 1.53 kB a sample).
BYTES_PER_STEP = 2500
BYTES_PER_SAMPLE = 1500
#: The budget holds 1.72 million steps without output; a record at 2 ms and 200 Hz fits 46 min.


class Case:
    """A validated case with its resolved vehicle.

    Build it with :func:`load_case` or :meth:`Case.from_dict`; derive variants with
    :meth:`with_overrides`.
    """

    def __init__(self, data: dict, source: str = "<case>", folder: Path | None = None):
        self.source = source
        self.folder = folder or Path.cwd()
        self._raw = copy.deepcopy(data)
        self.model: CaseModel = validate_model(CaseModel, data, source)
        m = self.model
        self.vehicle: Vehicle = load_vehicle(m.vehicle, m.overrides, m.scale, relative_to=self.folder, source=source)
        #: How messages name the vehicle (its file, or this case and the vehicle's name).
        self.vehicle_label = vehicle_label(m.vehicle, resolve_vehicle_source(m.vehicle, self.folder, source),
                                           source, bool(m.overrides or m.scale))
        self._check_consistency()

    @classmethod
    def from_dict(cls, data: dict, source: str = "<case>", folder: Path | None = None) -> Case:
        return cls(data, source, folder)

    # sections ------------------------------------------------------------------------
    @property
    def name(self) -> str:
        return self.model.name or Path(self.source).stem

    @property
    def track(self) -> TrackSection:
        return self.model.track

    @property
    def wheels(self) -> WheelsSection:
        return self.model.wheels

    @property
    def run(self) -> RunSection:
        return self.model.run

    @property
    def solver(self) -> SolverSection:
        return self.model.solver

    @property
    def output(self) -> OutputSection:
        return self.model.output

    def _check_consistency(self) -> None:
        problems = []
        src = self.source
        lo, hi = self.vehicle.speed_range_kmh
        for i, v in enumerate(self.run.speeds_kmh or []):
            if not lo <= v <= hi:
                problems.append(f"{src}: run.speeds_kmh[{i}]: {v:g} km/h is outside the vehicle's range "
                                f"{lo:g}-{hi:g} km/h")
        problems += self._profile_problems()
        if self.solver.step_s > 1.0 / self.run.sample_rate_hz:
            problems.append(f"{src}: solver.step_s: {self.solver.step_s:g} s is longer than the sample period "
                            f"{1.0 / self.run.sample_rate_hz:g} s of run.sample_rate_hz")
        if self.solver.step_s > 0.01:
            problems.append(f"{src}: solver.step_s: {self.solver.step_s:g} s is too long (at most 0.01 s)")
        problems += self._memory_problems()
        problems += self._route_problems()
        problems += self._train_problems()
        if self.track.guideway is not None:
            problems += guideway_problems(self.track.guideway, self.vehicle, f"{src}: track.guideway")
        if self.track.profile_csv is not None:
            from monorail_exu.inputs.profile_csv import profile_file_problems

            problems += profile_file_problems(self.profile_path, f"{src}: track.profile_csv: file "
                                                                f"'{self.track.profile_csv}'")
        tyre_names = {"all", "bogie_front", "bogie_rear", "axle_front_1", "axle_front_2", "axle_rear_1", "axle_rear_2"}
        from monorail_exu.model.layout import tyre_layout
        tyre_names |= {t.name for t in tyre_layout(self.vehicle) if t.kind == "driving"}
        for name, value in self.wheels.radius_offset_mm.items():
            car, own = _car_tyre(name)
            if own not in tyre_names or not own.startswith("driving_"):
                problems.append(f"{src}: wheels.radius_offset_mm.{name}: not a driving tyre "
                                "(driving_<front|rear>_<1|2>_<left|right>, on one car of a train "
                                "car<k>_driving_...)")
            elif car is not None and not 1 <= car <= self.n_cars:
                problems.append(f"{src}: wheels.radius_offset_mm.{name}: car {car} is beyond the "
                                + (f"train's cars 1-{self.n_cars} (train.cars)" if self.model.train is not None
                                   else "case's one car (no train section)"))
            elif abs(value) > 50:
                problems.append(f"{src}: wheels.radius_offset_mm.{name}: {value:g} mm is more than 50 mm")
        for i, d in enumerate(self.wheels.out_of_round):
            for t in [d.tyres] if isinstance(d.tyres, str) else d.tyres:
                if t not in tyre_names:
                    import difflib
                    hint = difflib.get_close_matches(t, sorted(tyre_names), n=1)
                    problems.append(f"{src}: wheels.out_of_round[{i}].tyres: unknown tyre group '{t}'"
                                    + (f" (did you mean '{hint[0]}'?)" if hint else ""))
        if problems:
            raise CaseError("\n".join(problems))

    def check_runs_once(self) -> None:
        """Refuse two speeds of ``run.speeds_kmh`` that would be one run file (``run_<v:g>kmh.csv``).

        Checked where a case is read to be run (:func:`load_case`), so that ``run`` stops
        before any simulation; a case built in Python for other uses (the diagnosis lists a
        data set's speeds, repeated where runs were at one speed) is not refused.

        Raises
        ------
        CaseError
            ``file: run.speeds_kmh: entry 2 (60 km/h) repeats entry 1: ...``.
        """
        first: dict[str, int] = {}
        for i, v in enumerate(self.run.speeds_kmh or []):
            name = f"{v:g}"   # the run file's name, as simulation.run.run_file_name writes it
            if name in first:
                raise CaseError(f"{self.source}: run.speeds_kmh: entry {i} ({v:g} km/h) repeats entry {first[name]}: "
                                f"each speed is one run, written to run_{name}kmh.csv")
            first[name] = i

    def _memory_problems(self) -> list[str]:
        """The memory budget of one speed: its solver steps and its output samples."""
        run = self.run
        steps = (run.run_in_s + run.duration_s) / self.solver.step_s
        samples = run.duration_s * run.sample_rate_hz
        guideway = guideway_run_bytes(self.track.guideway, run, self.vehicle, steps, samples)
        cars = self.n_cars   # every car has its own sensors, tyres and inputs
        if cars * (steps * BYTES_PER_STEP + samples * BYTES_PER_SAMPLE) + guideway <= MEMORY_BUDGET_BYTES:
            return []
        on_guideway = (f" and {guideway / 2**30:.3g} GiB for the guideway's modes and mid-span channels"
                       if guideway else "")
        return [f"{self.source}: run.duration_s: {run.duration_s:g} s after a run-in of {run.run_in_s:g} s needs "
                f"{steps:.3g} solver steps of {self.solver.step_s:g} s and {samples:.3g} output samples at "
                f"{run.sample_rate_hz:g} Hz per speed, more than fit the memory budget of "
                f"{MEMORY_BUDGET_BYTES / 2**30:g} GiB (at {BYTES_PER_STEP / 1e3:g} kB a step and "
                f"{BYTES_PER_SAMPLE / 1e3:g} kB a sample{on_guideway}); record several shorter runs"]

    def _profile_problems(self) -> list[str]:
        """A speed profile's points above the vehicle's highest speed (a profile may pass below the lowest,
        down to rest), and segments whose jerk-limited reading needs more acceleration than the driving
        tyres' adhesion allows (U_max g: the whole weight rests on them)."""
        if self.run.speed_profile is None:
            return []
        from monorail_exu.inputs.speed_profile import profile_problems

        src, hi = self.source, self.vehicle.speed_range_kmh[1]
        out = [f"{src}: run.speed_profile[{i}]: {v:g} km/h at {t:g} s is above the vehicle's highest speed "
               f"{hi:g} km/h (speed_range_kmh)" for i, (t, v) in enumerate(self.run.speed_profile) if v > hi]
        adhesion = self.vehicle.driving_tyre.friction[1] * self.vehicle.gravity
        for i, what in profile_problems(self.run.speed_profile, self.run.jerk_limit_m_s3, adhesion):
            out.append(f"{src}: run.speed_profile[{i}]: {what} (at run.jerk_limit_m_s3 "
                       f"{self.run.jerk_limit_m_s3:g}), more than the driving tyres' adhesion allows, "
                       f"U_max g = {adhesion:.3g} m/s^2 (driving_tyre.friction)")
        return out

    # train ------------------------------------------------------------------------------
    @property
    def n_cars(self) -> int:
        """Number of cars simulated: ``train.cars``, 1 without a train."""
        return 1 if self.model.train is None else self.model.train.cars

    @property
    def train(self):
        """The case's :class:`~monorail_exu.model.train.Train` (cars, spacing, coupler), or None for one car."""
        if self.model.train is None:
            return None
        from monorail_exu.model.train import train_of

        return train_of(self.vehicle, self.model.train)

    def _train_problems(self) -> list[str]:
        """What a train refuses: overlapping cars, out-of-round on a car beyond the train, and the features a
        train does not run with yet (one line each)."""
        src, t = self.source, self.model.train
        cars = self.n_cars
        out = [f"{src}: wheels.out_of_round[{i}].car: car {d.car} is beyond the "
               + (f"train's cars 1-{cars} (train.cars)" if t is not None else "case's one car (no train section)")
               for i, d in enumerate(self.wheels.out_of_round) if d.car is not None and d.car > cars]
        if t is None:
            return out
        length = self.vehicle.car_body.length
        if t.car_spacing_m is not None and t.car_spacing_m <= length:
            out.append(f"{src}: train.car_spacing_m: {t.car_spacing_m:g} m is not more than the car body's length "
                       f"{length:g} m (car_body.length): the cars would overlap")
        for i, k in enumerate(t.powered or []):
            if k > t.cars:
                out.append(f"{src}: train.powered[{i}]: car {k} is beyond the train's cars 1-{t.cars} (train.cars)")
            elif k in t.powered[:i]:
                out.append(f"{src}: train.powered[{i}]: car {k} is named twice")
        unsupported = [
            ("track.route", any(seg.type != "straight" for seg in self.track.route), "a curved route"),
            ("track.guideway", self.track.guideway is not None, "a flexible guideway"),
            ("car_body.bending.enabled", self.vehicle.car_body.bending.enabled, "the car body's bending mode"),
            ("air_spring.model", self.vehicle.air_spring.model == "reservoir", "reservoir air springs"),
        ]
        for key, present, what in unsupported:
            if present:
                out.append(f"{src}: {key}: a train (train.cars: {t.cars}) does not run with {what} yet")
        return out

    # route ------------------------------------------------------------------------------
    def _route_problems(self) -> list[str]:
        from monorail_exu.inputs.route import route_problems

        return route_problems([seg.model_dump() for seg in self.track.route], self.vehicle.min_curve_radius_m,
                              f"{self.source}: track.route")

    @property
    def route(self):
        """The track's :class:`~monorail_exu.inputs.route.Route`, or None for a straight beam."""
        from monorail_exu.inputs.route import Route

        route = Route([seg.model_dump() for seg in self.track.route]) if self.track.route else None
        return None if route is None or route.is_straight else route

    def refuse_curved_route(self, what: str) -> None:
        """Refuse a curved route in a straight-beam tool (``what``: the linear path, modes, diagnose).

        Raises
        ------
        CaseError
            One line naming the file and ``track.route``.
        """
        if self.route is not None:
            raise CaseError(f"{self.source}: track.route: {what} works on a straight beam only; this route has "
                            "curves (run the case in the time domain: monorail-exu run)")

    def refuse_guideway(self, what: str) -> None:
        """Refuse a flexible guideway in a rigid-beam tool (``what``), with one :class:`CaseError` line."""
        if self.track.guideway is not None:
            raise CaseError(f"{self.source}: track.guideway: {what} works on a rigid beam only; this case has a "
                            "flexible guideway (run the case in the time domain: monorail-exu run)")

    @property
    def profile_path(self) -> Path | None:
        if self.track.profile_csv is None:
            return None
        p = Path(self.track.profile_csv)
        return p if p.is_absolute() else self.folder / p

    # variants --------------------------------------------------------------------------
    def with_overrides(self, changes: dict[str, Any]) -> Case:
        """A new case with dotted keys replaced.

        ``{"run.speeds_kmh": [60], "scale.car_body.mass": 1.5,
        "overrides.air_spring.vertical_stiffness": 4.5e5,
        "wheels.out_of_round[0].amplitude_mm": 3}``: keys follow
        :mod:`monorail_exu.config.keys`; see :func:`apply_changes`.

        Raises
        ------
        CaseError
            A malformed key, a key the case schema does not have (with a
            did-you-mean), a list index that does not exist, or an invalid result.
        """
        where = {key: f"{self.source}: {key}" for key in changes}
        for key in changes:
            check_case_key(key, where[key], full_hint=False)
        return Case(apply_changes(self._raw, changes, where), self.source, self.folder)

    def to_dict(self) -> dict:
        """The case as given (no defaults filled in)."""
        return copy.deepcopy(self._raw)

    def resolved(self) -> dict:
        """Every key with its default filled in, and the resolved vehicle."""
        out = self.model.model_dump(by_alias=True, mode="json")
        for key in ("speeds_kmh", "speed_profile"):   # the one of the two that is not used
            if out["run"][key] is None:
                del out["run"][key]
        out["name"] = self.name
        out["resolved_vehicle"] = self.vehicle.model_dump(mode="json")
        return out

    def __repr__(self) -> str:
        return f"Case({self.name!r}, vehicle={self.vehicle.name!r}, speeds_kmh={self.run.speeds_kmh})"


def _car_tyre(name: str) -> tuple[int | None, str]:
    """``car2_driving_front_1_left`` -> (2, ``driving_front_1_left``); a name without a car prefix -> (None, name)."""
    import re

    m = re.fullmatch(r"car(\d+)_(.+)", name)
    return (int(m.group(1)), m.group(2)) if m else (None, name)


def split_vehicle_key(key: str) -> tuple[str, str] | None:
    """``scale.car_body.mass`` -> ``('scale', 'car_body.mass')``; None for a case key.

    Keys under ``scale.`` and ``overrides.`` name vehicle parameters (as in the
    vehicle file); the rest of such a key is the key of the ``scale`` /
    ``overrides`` mapping.
    """
    head, _, rest = key.partition(".")
    return (head, rest) if head in ("scale", "overrides") and rest else None


def check_case_key(key: str, where: str, full_hint: bool = True) -> None:
    """Refuse a malformed key, or a case key the case schema has no place for.

    Vehicle keys (``scale.`` / ``overrides.``) are checked for their form only:
    the vehicle checks their names when the case is built.

    Raises
    ------
    CaseError
        ``where: problem``, with a did-you-mean suggestion for an unknown name.
    """
    parts = parse_key(key, where)
    if split_vehicle_key(key) is None:
        check_model_key(CaseModel, parts, where, full_hint=full_hint)


def apply_changes(data: dict, changes: dict[str, Any], where: dict[str, str] | None = None) -> dict:
    """Copy of a raw case mapping with dotted-key changes applied.

    Keys under ``scale.`` / ``overrides.`` set an entry of that mapping (the
    factor or value of a vehicle parameter); any other key is set in the case,
    creating missing sections, while a list index (``wheels.out_of_round[0]``)
    must exist in ``data``. The values are copied.

    Parameters
    ----------
    data : dict
        Raw case mapping (:meth:`Case.to_dict`).
    changes : dict
        Dotted key -> value.
    where : dict, optional
        Dotted key -> prefix of its error messages (default: the key).

    Raises
    ------
    CaseError
        A malformed key, an index that does not exist, a section that is a value.
    """
    out = copy.deepcopy(data)
    for key, value in changes.items():
        place = (where or {}).get(key, key)
        value = copy.deepcopy(value)
        vehicle_key = split_vehicle_key(key)
        if vehicle_key is not None:
            head, rest = vehicle_key
            parse_key(rest, place)
            section = out.setdefault(head, {})
            if not isinstance(section, dict):
                raise CaseError(f"{place}: the case's {head} is not a mapping")
            section[rest] = value
            continue
        parts = parse_key(key, place)
        if parts[0] == "format":
            raise CaseError(f"{place}: the format of a case cannot be changed")
        set_key(out, parts, value, place, create=True)
    return out


class CommandLineChanges(dict):
    """Dotted key -> value of ``--set`` items, remembering each item as it was typed
    (``given``: key -> ``--set KEY=VALUE``), so that a problem it causes is named by it."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.given: dict[str, str] = {}


def _set_annotation(key: str, where: str) -> Any:
    """The type a ``--set`` key holds (None where it is free, or a ``scale`` factor); a name
    the case schema (or, under ``overrides.`` and ``scale.``, the vehicle schema) does not
    have is refused with a did-you-mean."""
    vehicle_key = split_vehicle_key(key)
    if vehicle_key is None:
        return check_model_key(CaseModel, parse_key(key, where), where, full_hint=False)
    head, rest = vehicle_key
    try:
        annotation = check_model_key(Vehicle, parse_key(rest, where), where)
    except CaseError as exc:
        raise CaseError(str(exc).replace("(did you mean '", f"(did you mean '{head}.")) from None
    return None if head == "scale" else annotation


def _set_value(text: str, where: str) -> Any:
    try:
        return parse_bounded_yaml(text)
    except YamlProblem as exc:
        raise UsageError(f"{where}: value is not valid YAML ({exc.problem})") from None


def parse_set(items: list[str]) -> dict[str, Any]:
    """``KEY=VALUE`` strings of the command line to a dict (values parsed as YAML).

    Keys follow :mod:`monorail_exu.config.keys` (``wheels.out_of_round[0].amplitude_mm=3``).
    A key that holds a list of plain values takes the command line's list syntax too:
    ``run.speeds_kmh=40,60`` is ``[40, 60]``, and a single value ``run.speeds_kmh=60`` is
    ``[60]`` (:func:`~monorail_exu.config.keys.list_syntax`).

    Returns
    -------
    CommandLineChanges
        A dict, which also remembers each item as typed (``given``).

    Raises
    ------
    CaseError
        ``--set ITEM: problem`` for a missing ``=``, a malformed or unknown key or a value
        that is not YAML.
    """
    out = CommandLineChanges()
    for item in items or []:
        key, sep, value = item.partition("=")
        key = key.strip()
        where = f"--set {item}"
        if not sep or not key:
            raise UsageError(f"{where}: expected KEY=VALUE, e.g. run.speeds_kmh=[60]")
        annotation = _set_annotation(key, where)
        out[key] = list_syntax(annotation, _set_value(value, where), lambda t, w=where: _set_value(t, w), where)
        out.given[key] = where
    return out


_PROBLEM = re.compile(r"(?P<path>[A-Za-z_][\w\-]*(?:\[\d+\]|\.[A-Za-z_][\w\-]*)*): (?P<msg>.*)$")


def _name_set_items(exc: CaseError, source: str, given: dict[str, str]) -> CaseError:
    """The problems of a case changed by ``--set`` (its file was valid without them), each
    named by the item that caused it: ``--set KEY=VALUE: problem``; one that no item's key
    explains gets ``(after --set ...)``."""
    lines = []
    for line in str(exc).splitlines():
        rest = next((line[len(p):] for p in (f"{source}: ",) if line.startswith(p)), None)
        if rest is None and line.startswith(f"{source} (vehicle ") and "): " in line:
            rest = line.split("): ", 1)[1]
        m = _PROBLEM.match(rest) if rest is not None else None
        item = None
        if m is not None:
            path = m.group("path")
            for key, where in given.items():
                vehicle_key = split_vehicle_key(key)
                for form in (key, vehicle_key[1] if vehicle_key else key):
                    if path == form:
                        item = f"{where}: {m.group('msg')}"
                    elif path.startswith((form + ".", form + "[")) and item is None:
                        item = f"{where}: {path}: {m.group('msg')}"
        lines.append(item or f"{line} (after {', '.join(given.values())})")
    return CaseError("\n".join(lines))


def load_case(path: str | Path, changes: dict[str, Any] | None = None) -> Case:
    """Read, validate and resolve a case file.

    Parameters
    ----------
    path : str or Path
        The YAML case file (``format: monorail-case/1``).
    changes : dict, optional
        Dotted-key changes applied before validation (see :meth:`Case.with_overrides`).

    Notes
    -----
    Besides the checks of :class:`Case`: each speed once (:meth:`Case.check_runs_once`);
    the user's slips are logged as warnings (:func:`~monorail_exu.config.plausibility.case_slips`).
    A problem that ``--set`` items (:func:`parse_set`) cause is named by the item.

    Raises
    ------
    CaseError
        One line per problem, naming the file and the key path.
    """
    path = Path(path)
    data = read_yaml(path)
    fmt = data.get("format")
    if fmt != CASE_FORMAT:
        raise CaseError(f"{path}: format: expected '{CASE_FORMAT}' (got {fmt!r})")
    case = Case(data, str(path), path.parent)
    case.check_runs_once()
    given = getattr(changes, "given", None)
    if changes:
        try:
            case = case.with_overrides(changes)
            case.check_runs_once()
        except CaseError as exc:
            if not given:
                raise
            raise _name_set_items(exc, str(path), given) from None
    for line in case_slips(case):
        log.warning(line)
    return case
