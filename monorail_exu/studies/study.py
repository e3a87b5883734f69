"""Parameter studies (``format: monorail-study/1``): many variants of a case, many speeds.

A study file names a base case, dotted changes applied to every variant, the
speeds, and the variants: keys varied ``one_at_a_time`` (each alone, the others at
the base value) and/or a full-factorial ``grid``::

    format: monorail-study/1
    name: fig14_scaling            # optional, default: the file stem
    description: ...
    base: ../chongqing_oor.yaml    # case file, relative to the study file
    mode: time                     # time (Exudyn runs) or linear (frequency domain)
    changes: {run.duration_s: 20}  # optional, applied to every variant
    speeds_kmh: [40, 50, 60, 70]   # optional, default: the base case's run.speeds_kmh
    one_at_a_time:
      scale.car_body.mass: [0.2, 0.4, 0.6]
      overrides.air_spring.vertical_damping: [1.0e4, 2.0e4]
    grid:
      wheels.out_of_round[0].amplitude_mm: [2, 4, 6]
      track.seed: [1, 2]

Dotted keys follow :meth:`monorail_exu.config.case.Case.with_overrides`: keys under
``scale.`` and ``overrides.`` are vehicle parameters (as in the vehicle file), all
other keys are case keys, where list entries are addressed with an index
(``wheels.out_of_round[0].amplitude_mm``); a key without an index such as
``wheels.out_of_round`` takes a whole list as its value. Every variant is
validated before anything runs; a problem is reported as
``study.yaml: one_at_a_time.scale.car_body.mas: unknown key 'mas' (did you mean
'scale.car_body.mass'?)``.

Write large numbers with a decimal point (``1.0e5``, not ``1e5``): YAML 1.1, which
PyYAML reads, takes ``1e5`` for a string.

A *task* is one variant at one speed. Tasks are keyed by the content of what they
compute (see :func:`task_key`), each finished task is stored at once in
``<out>/tasks/<key>.json``, and a rerun computes only what is missing: a study can
be interrupted, extended or changed and run again. The key covers the resolved
case, the mode and the package version, not the code itself: after changing the
model's code without a version bump, use a new results folder. The results folder
holds ``study.csv`` (one row per task), ``study.resolved.yaml`` and ``plots/``.

Tasks run on local processes (all cores by default) or, with ``scheduler=``, on a
Dask distributed cluster whose workers have monorail-exu installed (the worker
function :func:`run_task` is sent by reference).
"""
from __future__ import annotations

import copy
import csv
import dataclasses
import difflib
import hashlib
import io
import json
import logging
import multiprocessing
import os
import re
import sys
import tempfile
import time
import traceback
import types
import typing
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import yaml
from pydantic import Field

from monorail_exu import __version__
from monorail_exu.config.case import CASE_FORMAT, Case, CaseModel, load_case
from monorail_exu.config.schema import Strict, read_yaml, validate_model
from monorail_exu.errors import CaseError

log = logging.getLogger(__name__)

STUDY_FORMAT = "monorail-study/1"

#: Metrics of a task that measure the computer, not the vehicle (they differ between
#: identical runs).
TIMING_KEYS = ("solver_wall_s", "real_time_factor", "task_wall_s")

#: Sections of the resolved case left out of the task key: labels, output switches,
#: and ``scale`` / ``overrides``, whose whole effect is in ``resolved_vehicle``.
KEY_EXCLUDED = ("name", "description", "output", "scale", "overrides")

#: study.csv is rewritten after this many finished tasks.
CSV_EVERY = 10

_NAME = r"[A-Za-z_][A-Za-z0-9_\-]*"
_KEY_RE = re.compile(rf"^{_NAME}(\[\d+\])*(\.{_NAME}(\[\d+\])*)*$")
_VEHICLE_KEY_RE = re.compile(rf"^{_NAME}(\.{_NAME})*$")


# -- the study file ---------------------------------------------------------------------
class StudyModel(Strict):
    """Schema of a study file (see the module docstring)."""

    format: Literal["monorail-study/1"]
    name: str | None = None
    description: str = ""
    base: str = Field(description="case file, relative to the study file")
    mode: Literal["time", "linear"] = "time"
    changes: dict[str, Any] = Field(default_factory=dict)
    speeds_kmh: typing.Annotated[list[typing.Annotated[float, Field(gt=0)]], Field(min_length=1)] | None = None
    one_at_a_time: dict[str, typing.Annotated[list[Any], Field(min_length=1)]] = Field(default_factory=dict)
    grid: dict[str, typing.Annotated[list[Any], Field(min_length=1)]] = Field(default_factory=dict)


@dataclass
class Study:
    """A validated study: its variants (each a validated :class:`Case`) and speeds.

    Build it with :func:`load_study` (a study file) or :meth:`Study.from_cases`
    (variants made in Python).

    Attributes
    ----------
    name : str
        Name of the study; the default results folder is ``results/<name>/``.
    base : Case
        The base case (without the study's ``changes``).
    variants : list of dict
        One dict per variant: ``label`` (str), ``group`` (the key varied alone for a
        one-at-a-time variant, ``grid``, ``base`` or ``custom``), ``changes``
        (dotted key -> value, relative to the base case; None for
        :meth:`from_cases` variants) and ``parameters`` (each varied key -> its
        value in this variant; the columns of ``study.csv``).
    speeds_kmh : list of float
        Every variant runs at every speed, km/h.
    mode : {'time', 'linear'}
        ``time``: Exudyn time-domain runs; ``linear``: the frequency-domain path.
    varied_keys : list of str
        The keys of ``parameters``, in the order of the study file.
    """

    name: str
    base: Case
    variants: list[dict]
    speeds_kmh: list[float]
    mode: str = "time"
    description: str = ""
    source: str = "<study>"
    varied_keys: list[str] = field(default_factory=list)
    one_at_a_time_keys: list[str] = field(default_factory=list)
    spec: dict = field(default_factory=dict, repr=False)
    cases: list[Case] = field(default_factory=list, repr=False)

    # construction ---------------------------------------------------------------------
    @classmethod
    def from_cases(cls, name: str, cases: Sequence[Case], *, labels: Sequence[str] | None = None,
                   parameters: Sequence[dict] | None = None, speeds_kmh: Sequence[float] | None = None,
                   mode: str = "time", base: Case | None = None, description: str = "") -> Study:
        """A study of cases built in Python (e.g. with :meth:`Case.with_overrides`).

        Parameters
        ----------
        name : str
            Study name (default results folder ``results/<name>/``).
        cases : sequence of Case
            One case per variant; their ``run.speeds_kmh`` are ignored.
        labels : sequence of str, optional
            Variant labels (default ``variant_0``, ``variant_1``, ...).
        parameters : sequence of dict, optional
            Per variant, the values to tabulate (column name -> value).
        speeds_kmh : sequence of float, optional
            Speeds of every variant (default: the first case's ``run.speeds_kmh``).
        mode : {'time', 'linear'}
        base : Case, optional
            Reference case recorded in ``study.resolved.yaml`` (default the first case).
        description : str

        Raises
        ------
        CaseError
            A speed outside a vehicle's range, or mismatched lengths.
        """
        cases = list(cases)
        if not cases:
            raise CaseError(f"study {name}: no cases given")
        if mode not in ("time", "linear"):
            raise CaseError(f"study {name}: mode: expected 'time' or 'linear' (got {mode!r})")
        labels = list(labels) if labels is not None else [f"variant_{i}" for i in range(len(cases))]
        parameters = [_plain(dict(p)) for p in parameters] if parameters is not None else [{} for _ in cases]
        if len(labels) != len(cases) or len(parameters) != len(cases):
            raise CaseError(f"study {name}: labels and parameters must have one entry per case")
        speeds = [float(s) for s in (speeds_kmh if speeds_kmh is not None else cases[0].run.speeds_kmh)]
        checked = []
        for label, case in zip(labels, cases):
            try:
                checked.append(case.with_overrides({"run.speeds_kmh": speeds}))
            except CaseError as exc:
                raise CaseError(f"study {name}: variant '{label}': {exc}") from None
        keys: list[str] = []
        for p in parameters:
            keys += [k for k in p if k not in keys]
        variants = [{"label": lab, "group": "custom", "changes": None, "parameters": p}
                    for lab, p in zip(_unique_labels(labels), parameters)]
        return cls(name=name, base=base or cases[0], variants=variants, speeds_kmh=speeds, mode=mode,
                   description=description, source=f"<study {name}>", varied_keys=keys, cases=checked,
                   spec={"format": STUDY_FORMAT, "name": name, "description": description, "mode": mode,
                         "speeds_kmh": speeds})

    def subset(self, indices: Sequence[int]) -> Study:
        """The same study restricted to some variants (by index in :attr:`variants`)."""
        idx = list(indices)
        return dataclasses.replace(self, variants=[self.variants[i] for i in idx],
                                   cases=[self.cases[i] for i in idx])

    # tasks ----------------------------------------------------------------------------
    def tasks(self) -> list[Task]:
        """Every (variant, speed) of the study, variants first, with its key."""
        out = []
        for i, (variant, case) in enumerate(zip(self.variants, self.cases)):
            resolved = case.resolved()
            profile = _profile_digest(case)
            for speed in self.speeds_kmh:
                out.append(Task(i, variant["label"], float(speed),
                                task_key(resolved, speed, self.mode, profile_sha256=profile)))
        return out

    def task_args(self, task: Task) -> tuple:
        """The plain, picklable arguments of :func:`run_task` for one task."""
        case = self.cases[task.variant]
        data = case.to_dict()
        data.setdefault("run", {})["speeds_kmh"] = [task.speed_kmh]
        return (data, case.source, str(case.folder), task.speed_kmh, self.mode)

    def __repr__(self) -> str:
        return (f"Study({self.name!r}, mode={self.mode!r}, {len(self.variants)} variants x "
                f"{len(self.speeds_kmh)} speeds)")


@dataclass(frozen=True)
class Task:
    """One variant at one speed.

    Attributes
    ----------
    variant : int
        Index into :attr:`Study.variants`.
    label : str
    speed_kmh : float
    key : str
        Content hash, see :func:`task_key`; identical variants share a key.
    """

    variant: int
    label: str
    speed_kmh: float
    key: str


def task_key(resolved_case: dict, speed_kmh: float, mode: str, profile_sha256: str | None = None) -> str:
    """Content key of a task: what it computes, and with which version of the package.

    sha256 of the JSON (``sort_keys=True``) of the resolved case with
    ``run.speeds_kmh`` set to ``[speed]``, the mode and ``monorail_exu.__version__``.
    The sections of :data:`KEY_EXCLUDED` are left out (``scale`` and ``overrides``
    act only through ``resolved_vehicle``, which is kept), so that e.g. a scale
    factor of 1.0 shares the base case's task. A measured profile
    (``track.profile_csv``) enters by the digest of its content.

    Parameters
    ----------
    resolved_case : dict
        :meth:`Case.resolved` of the variant.
    speed_kmh : float
    mode : str
    profile_sha256 : str, optional

    Returns
    -------
    str
        64 hex digits.
    """
    data = {k: v for k, v in resolved_case.items() if k not in KEY_EXCLUDED}
    data["run"] = dict(data.get("run", {}), speeds_kmh=[float(speed_kmh)])
    payload = {"case": data, "mode": mode, "version": __version__}
    if profile_sha256:
        payload["profile_sha256"] = profile_sha256
    return hashlib.sha256(json.dumps(payload, sort_keys=True).encode("utf-8")).hexdigest()


def _profile_digest(case: Case) -> str | None:
    path = case.profile_path
    if path is None or not path.exists():
        return None
    return hashlib.sha256(path.read_bytes()).hexdigest()


# -- dotted keys with list indices --------------------------------------------------------
def parse_key(key: str, where: str) -> list[str | int]:
    """``wheels.out_of_round[0].amplitude_mm`` -> ``['wheels', 'out_of_round', 0, 'amplitude_mm']``.

    Raises
    ------
    CaseError
        If ``key`` is not a dotted key.
    """
    if not isinstance(key, str) or not _KEY_RE.match(key):
        raise CaseError(f"{where}: not a dotted key (expected e.g. scale.car_body.mass or "
                        f"wheels.out_of_round[0].amplitude_mm)")
    parts: list[str | int] = []
    for piece in key.split("."):
        name, *indices = re.split(r"\[", piece)
        parts.append(name)
        parts += [int(i.rstrip("]")) for i in indices]
    return parts


def _join(parts: Sequence[str | int]) -> str:
    out = ""
    for p in parts:
        out += f"[{p}]" if isinstance(p, int) else ("." if out else "") + p
    return out


def _unwrap(annotation):
    """Strip Optional[...] and Annotated[...] from an annotation."""
    while True:
        origin = typing.get_origin(annotation)
        if origin is typing.Annotated:
            annotation = typing.get_args(annotation)[0]
        elif origin in (typing.Union, types.UnionType):
            args = [a for a in typing.get_args(annotation) if a is not type(None)]
            if len(args) != 1:
                return annotation
            annotation = args[0]
        else:
            return annotation


def _is_model(annotation) -> bool:
    return isinstance(annotation, type) and hasattr(annotation, "model_fields")


def _check_case_key(parts: list, where: str, key: str) -> None:
    """Refuse a case key path the case schema does not have (with a did-you-mean)."""
    annotation: Any = CaseModel
    for i, part in enumerate(parts):
        done = _join(parts[:i])
        annotation = _unwrap(annotation)
        if isinstance(part, int):
            if typing.get_origin(annotation) is not list:
                raise CaseError(f"{where}: '{done}' is not a list (no index [{part}])")
            annotation = typing.get_args(annotation)[0]
            continue
        if not _is_model(annotation):
            if typing.get_origin(annotation) is dict:
                return  # free mapping (overrides / scale as a whole)
            raise CaseError(f"{where}: '{done}' is a value, not a section")
        fields = {(info.alias or name): info for name, info in annotation.model_fields.items()}
        if part not in fields:
            hint = difflib.get_close_matches(part, list(fields), n=1)
            msg = f"{where}: unknown key '{part}'"
            if hint:
                msg += f" (did you mean '{_join(parts[:i] + [hint[0]] + parts[i + 1:])}'?)"
            else:
                msg += f" (expected one of: {', '.join(sorted(fields))})"
            raise CaseError(msg)
        annotation = fields[part].annotation


def _vehicle_paths(data: Any, prefix: str = "") -> list[str]:
    out = []
    if isinstance(data, dict):
        for k, v in data.items():
            p = f"{prefix}.{k}" if prefix else str(k)
            out.append(p)
            out += _vehicle_paths(v, p)
    return out


def _check_vehicle_key(head: str, rest: str, vehicle_raw: dict, where: str) -> None:
    """Refuse a vehicle parameter path the vehicle file does not have."""
    if not _VEHICLE_KEY_RE.match(rest):
        raise CaseError(f"{where}: vehicle parameters take no list index; give the whole list "
                        f"(e.g. {head}.car_body.inertia: [...])")
    node: Any = vehicle_raw
    parts = rest.split(".")
    for i, part in enumerate(parts):
        if not isinstance(node, dict):
            raise CaseError(f"{where}: '{'.'.join(parts[:i])}' is a value, not a section")
        if part not in node:
            candidates = _vehicle_paths(vehicle_raw)
            hint = difflib.get_close_matches(rest, candidates, n=1, cutoff=0.7)
            if not hint:
                local = difflib.get_close_matches(part, [str(k) for k in node], n=1)
                hint = [".".join(parts[:i] + local)] if local else []
            msg = f"{where}: unknown vehicle parameter '{rest}'"
            if hint:
                msg += f" (did you mean '{head}.{hint[0]}'?)"
            raise CaseError(msg)
        node = node[part]


def check_key(key: str, base: Case, where: str) -> None:
    """Check that a dotted study key names something of the case or its vehicle.

    Raises
    ------
    CaseError
        ``where: problem`` with a did-you-mean suggestion.
    """
    parts = parse_key(key, where)
    head = parts[0]
    if head in ("scale", "overrides") and len(parts) > 1:
        from monorail_exu.config.vehicle import vehicle_data

        rest = key.partition(".")[2]
        raw, _ = vehicle_data(base.model.vehicle, base.folder, base.source)
        _check_vehicle_key(head, rest, raw, where)
        return
    if parts[:2] == ["run", "speeds_kmh"]:
        raise CaseError(f"{where}: the speeds of a study are its top-level speeds_kmh")
    if head == "format":
        raise CaseError(f"{where}: the format of the base case cannot be changed")
    _check_case_key(parts, where, key)


def apply_changes(data: dict, changes: dict[str, Any], where: dict[str, str]) -> dict:
    """Copy of a raw case mapping with dotted changes applied.

    Same semantics as :meth:`Case.with_overrides` (``scale.`` / ``overrides.`` keys
    are vehicle parameters; missing sections are created), plus list indices
    (``wheels.out_of_round[0].amplitude_mm``), which must exist.

    Parameters
    ----------
    data : dict
        Raw case mapping (:meth:`Case.to_dict`).
    changes : dict
        Dotted key -> value.
    where : dict
        Dotted key -> prefix of its error messages (``file: section.key``).
    """
    out = copy.deepcopy(data)
    for key, value in changes.items():
        value = copy.deepcopy(value)
        head, _, rest = key.partition(".")
        if head in ("scale", "overrides") and rest:
            section = out.setdefault(head, {})
            if not isinstance(section, dict):
                raise CaseError(f"{where[key]}: the base case's {head} is not a mapping")
            section[rest] = value
            continue
        parts = parse_key(key, where[key])
        node: Any = out
        for i, part in enumerate(parts):
            last = i == len(parts) - 1
            if isinstance(part, int):
                if not isinstance(node, list) or part >= len(node):
                    n = len(node) if isinstance(node, list) else 0
                    raise CaseError(f"{where[key]}: index [{part}] does not exist ('{_join(parts[:i])}' "
                                    f"has {n} entr{'y' if n == 1 else 'ies'} in the base case)")
            elif not isinstance(node, dict):
                raise CaseError(f"{where[key]}: '{_join(parts[:i])}' is not a section")
            if last:
                node[part] = value
            else:
                nxt = node[part] if isinstance(part, int) else node.get(part)
                if nxt is None:
                    if isinstance(parts[i + 1], int):
                        raise CaseError(f"{where[key]}: index [{parts[i + 1]}] does not exist "
                                        f"('{_join(parts[:i + 1])}' is not set in the base case)")
                    nxt = node[part] = {}
                node = nxt
    return out


def value_of(case: Case, key: str) -> Any:
    """The value a dotted study key has in a case (a scale factor, a vehicle
    parameter or a resolved case value; None if unset)."""
    head, _, rest = key.partition(".")
    if head == "scale" and rest:
        return case.model.scale.get(rest, 1.0)
    if head == "overrides" and rest:
        node: Any = case.vehicle.model_dump(mode="json")
        parts = rest.split(".")
    else:
        node = case.resolved()
        parts = parse_key(key, key)
    for part in parts:
        try:
            node = node[part]
        except (KeyError, IndexError, TypeError):
            return None
    return node


# -- loading and validating a study ------------------------------------------------------
def _format_value(v: Any) -> str:
    if isinstance(v, bool) or v is None:
        return json.dumps(v)
    if isinstance(v, float):
        return f"{v:.6g}"
    if isinstance(v, (int, str)):
        return str(v)
    return json.dumps(v, separators=(",", ":"))


def _unique_labels(labels: list[str]) -> list[str]:
    seen: dict[str, int] = {}
    out = []
    for lab in labels:
        n = seen.get(lab, 0)
        seen[lab] = n + 1
        out.append(lab if n == 0 else f"{lab} #{n + 1}")
    return out


_LINE_RE = re.compile(r"^(?P<path>[^:]+): (?P<msg>.*)$")


def _rewrite_errors(exc: CaseError, src: str, origins: dict[str, str], label: str | None) -> list[str]:
    """Attribute the lines of a variant's CaseError to the study keys that caused them.

    The variant case is built with ``source=src`` (the study file), so its lines read
    ``src: <case path>: msg`` or ``src (vehicle X): <vehicle path>: msg``.
    ``origins`` maps each changed key to its place in the study (``changes.K`` or
    ``one_at_a_time.K[i]``).
    """
    lines = []
    for line in str(exc).splitlines():
        rest = None
        for prefix in (f"{src}: ",):
            if line.startswith(prefix):
                rest = line[len(prefix):]
        if rest is None and line.startswith(f"{src} (vehicle "):
            rest = line.split("): ", 1)[1] if "): " in line else None
        if rest is None:
            lines.append(line)
            continue
        m = _LINE_RE.match(rest)
        place = None
        if m:
            path, msg = m.group("path"), m.group("msg")
            if path.startswith("run.speeds_kmh"):
                place = "speeds_kmh" + path[len("run.speeds_kmh"):]
            for key, where in origins.items():
                forms = [key]
                if key.startswith(("scale.", "overrides.")):
                    forms.append(key.partition(".")[2])
                for form in forms:
                    if path == form:
                        place = where
                    elif path.startswith((form + ".", form + "[")) and place is None:
                        place = f"{where} (at {path})"
            if place is not None:
                lines.append(f"{src}: {place}: {msg}")
                continue
        lines.append(f"{src}: variant '{label}': {rest}" if label else f"{src}: {rest}")
    return lines


def load_study(path: str | Path) -> Study:
    """Read and validate a study file and every one of its variants.

    Parameters
    ----------
    path : str or Path
        The YAML study file (``format: monorail-study/1``).

    Returns
    -------
    Study

    Raises
    ------
    CaseError
        One line per problem, ``file: key.path: problem``, with a did-you-mean
        suggestion for unknown keys; nothing has run.
    """
    path = Path(path)
    src = str(path)
    data = read_yaml(path)
    fmt = data.get("format")
    if fmt != STUDY_FORMAT:
        raise CaseError(f"{src}: format: expected '{STUDY_FORMAT}' (got {fmt!r})")
    spec: StudyModel = validate_model(StudyModel, data, src)

    base_path = Path(spec.base)
    if not base_path.is_absolute():
        base_path = path.parent / base_path
    if not base_path.is_file():
        raise CaseError(f"{src}: base: case file '{spec.base}' not found (looked for {base_path})")
    base = load_case(base_path)
    if base.to_dict().get("format") != CASE_FORMAT:  # pragma: no cover - load_case checks it
        raise CaseError(f"{src}: base: not a case file")

    # keys first: names, with did-you-mean, before any value is tried
    problems = []
    sections = (("changes", spec.changes), ("one_at_a_time", spec.one_at_a_time), ("grid", spec.grid))
    for section, mapping in sections:
        for key in mapping:
            try:
                check_key(key, base, f"{src}: {section}.{key}")
            except CaseError as exc:
                problems.append(str(exc))
    if problems:
        raise CaseError("\n".join(problems))

    speeds = [float(s) for s in (spec.speeds_kmh or base.run.speeds_kmh)]
    raw = base.to_dict()
    raw.setdefault("name", base.name)
    raw.setdefault("run", {})["speeds_kmh"] = speeds

    # variants: (label, group, {key: (value, place)})
    plans: list[tuple[str, str, dict[str, tuple[Any, str]]]] = []
    for key, values in spec.one_at_a_time.items():
        for i, v in enumerate(values):
            plans.append((f"{key}={_format_value(v)}", key, {key: (v, f"one_at_a_time.{key}[{i}]")}))
    if spec.grid:
        import itertools

        keys = list(spec.grid)
        for combo in itertools.product(*(list(enumerate(spec.grid[k])) for k in keys)):
            label = ", ".join(f"{k}={_format_value(v)}" for k, (_, v) in zip(keys, combo))
            plans.append((label, "grid", {k: (v, f"grid.{k}[{i}]") for k, (i, v) in zip(keys, combo)}))
    if not plans:
        plans.append(("base", "base", {}))

    def build(changes: dict[str, tuple[Any, str]], label: str | None) -> Case:
        all_changes = {k: (v, f"changes.{k}") for k, v in spec.changes.items()}
        all_changes.update(changes)
        origins = {k: f"{src}: {place}" for k, (_, place) in all_changes.items()}
        data_v = apply_changes(raw, {k: v for k, (v, _) in all_changes.items()}, origins)
        try:
            return Case(data_v, src, base.folder)
        except CaseError as exc:
            raise CaseError("\n".join(_rewrite_errors(exc, src, {k: p for k, (_, p) in all_changes.items()},
                                                      label))) from None

    build({}, None)  # the common changes alone: reported once, as changes.<key>
    cases, variants = [], []
    problems = []
    labels = _unique_labels([p[0] for p in plans])
    for (label, group, changes), unique in zip(plans, labels):
        try:
            cases.append(build(changes, unique))
        except CaseError as exc:
            problems += [line for line in str(exc).splitlines() if line not in problems]
            continue
        variants.append({"label": unique, "group": group,
                         "changes": {**spec.changes, **{k: v for k, (v, _) in changes.items()}}})
    if problems:
        raise CaseError("\n".join(problems))

    varied = list(spec.one_at_a_time) + [k for k in spec.grid if k not in spec.one_at_a_time]
    for variant, case in zip(variants, cases):
        variant["parameters"] = {k: value_of(case, k) for k in varied}
    resolved_spec = spec.model_dump(mode="json")
    resolved_spec["name"] = spec.name or path.stem
    resolved_spec["speeds_kmh"] = speeds
    return Study(name=spec.name or path.stem, base=base, variants=variants, speeds_kmh=speeds,
                 mode=spec.mode, description=spec.description, source=src, varied_keys=varied,
                 one_at_a_time_keys=list(spec.one_at_a_time), spec=resolved_spec, cases=cases)


# -- the unit of work ---------------------------------------------------------------------
class TaskError(Exception):
    """A task failed; carries the original exception's type, message and traceback
    as text (picklable whatever the original was)."""

    def __init__(self, message: str, traceback_text: str = ""):
        super().__init__(message)
        self.message = message
        self.traceback_text = traceback_text

    def __reduce__(self):
        return (TaskError, (self.message, self.traceback_text))


def _compute(case: Case, speed_kmh: float, mode: str) -> dict:
    """Metrics of one case at one speed (see :func:`run_task`)."""
    if mode == "linear":
        from monorail_exu.linear.path import linear_run_metrics

        return dict(linear_run_metrics(case, speed_kmh))
    from monorail_exu.simulation.metrics import flat_metrics
    from monorail_exu.simulation.run import simulate_run

    result = simulate_run(case, speed_kmh)
    metrics = flat_metrics(result.response, result.rolling_circumference_m)
    metrics["solver_wall_s"] = float(result.solver_wall_s)
    metrics["real_time_factor"] = float(result.real_time_factor)
    metrics["max_liftoff_s"] = float(max(result.liftoff_s.values(), default=0.0))
    return metrics


def run_task(case_data: dict, source: str, folder: str, speed_kmh: float, mode: str) -> dict:
    """Compute one task: the worker function of every executor (module level, plain data).

    Parameters
    ----------
    case_data : dict
        Raw case mapping of the variant (``run.speeds_kmh`` = ``[speed_kmh]``).
    source : str
        Name of the case's file, for messages.
    folder : str
        Folder relative paths of the case are resolved against.
    speed_kmh : float
    mode : {'time', 'linear'}
        ``time``: :func:`~monorail_exu.simulation.run.simulate_run` then
        :func:`~monorail_exu.simulation.metrics.flat_metrics` plus ``solver_wall_s``,
        ``real_time_factor`` and ``max_liftoff_s`` (longest lift-off of any tyre, s);
        ``linear``: ``monorail_exu.linear.path.linear_run_metrics``. Both add
        ``task_wall_s``.

    Returns
    -------
    dict
        Metric name -> float.

    Raises
    ------
    TaskError
        Whatever went wrong, as ``Type: message`` with the traceback text.
    """
    start = time.perf_counter()
    try:
        case = Case(case_data, source, Path(folder))
        metrics = _compute(case, float(speed_kmh), mode)
    except Exception as exc:
        raise TaskError(f"{type(exc).__name__}: {exc}", traceback.format_exc()) from None
    metrics["task_wall_s"] = time.perf_counter() - start
    return {k: _plain(v) for k, v in metrics.items()}


def _plain(v):
    """A metric or parameter value as a plain Python value (numpy scalars and arrays
    become float / int / list)."""
    if v is None or isinstance(v, (bool, str)):
        return v
    if isinstance(v, int):
        return int(v)
    if isinstance(v, float):
        return float(v)
    if isinstance(v, (list, tuple)):
        return [_plain(x) for x in v]
    if isinstance(v, dict):
        return {str(k): _plain(x) for k, x in v.items()}
    if hasattr(v, "tolist"):
        return _plain(v.tolist())
    try:
        return float(v)
    except (TypeError, ValueError):
        return str(v)


def _init_worker(parent_pid: int | None = None) -> None:
    """Set up a pool worker: ignore Ctrl-C (the main process stops the pool), and end
    when the main process dies (killed: no orphaned workers)."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if parent_pid is None:
        return
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(1, signal.SIGTERM, 0, 0, 0)  # PR_SET_PDEATHSIG
        except Exception:  # pragma: no cover - no prctl: the watchdog below does it
            pass
    if os.getppid() != parent_pid:  # the parent died before prctl took effect
        os._exit(1)
    import threading

    def watchdog():
        while True:
            time.sleep(2.0)
            if os.getppid() != parent_pid:
                os._exit(1)

    threading.Thread(target=watchdog, name="parent-watchdog", daemon=True).start()


# -- results ------------------------------------------------------------------------------
@dataclass
class StudyResult:
    """Rows of a study run and where they were written.

    Attributes
    ----------
    study : Study
    rows : list of dict
        One per task, in the study's order: ``variant``, ``group``, each varied key,
        ``speed_kmh``, every metric, ``error`` (empty when the task succeeded) and
        ``task`` (its key).
    failed : list of dict
        ``variant``, ``speed_kmh``, ``task`` and ``error`` of every failed task.
    out : Path
        The results folder.
    computed : int
        Tasks computed by this call (the others were found in ``out/tasks``).
    reused : int
        Tasks loaded from earlier runs.
    wall_s : float
        Wall time of this call, s.
    """

    study: Study
    rows: list[dict]
    failed: list[dict]
    out: Path
    computed: int = 0
    reused: int = 0
    wall_s: float = 0.0

    def table(self) -> list[dict]:
        """The rows (one dict per task)."""
        return self.rows

    @property
    def columns(self) -> list[str]:
        return table_columns(self.study, self.rows)

    def to_csv(self, path: str | Path) -> Path:
        """Write the rows as CSV (atomically); return the path."""
        path = Path(path)
        write_text_atomic(path, rows_to_csv(self.rows, self.columns))
        return path


def table_columns(study: Study, rows: list[dict]) -> list[str]:
    """Column order of ``study.csv``."""
    head = ["variant", "group", *study.varied_keys, "speed_kmh"]
    tail = ["error", "task"]
    metrics: list[str] = []
    for row in rows:
        metrics += [k for k in row if k not in head and k not in tail and k not in metrics]
    return head + metrics + tail


def rows_to_csv(rows: list[dict], columns: list[str]) -> str:
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(columns)
    for row in rows:
        writer.writerow([_csv_cell(row.get(c)) for c in columns])
    return buf.getvalue()


def _csv_cell(v):
    if v is None:
        return ""
    if isinstance(v, bool):
        return json.dumps(v)
    if isinstance(v, float):
        return repr(float(v))
    if isinstance(v, (dict, list, tuple, bool)):
        return json.dumps(v)
    return v


def write_text_atomic(path: Path, text: str) -> None:
    """Write a file through a temporary file in the same folder and os.replace."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="") as f:
            f.write(text)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def default_study_out(study: Study) -> Path:
    """``results/<study name>/``."""
    return Path("results") / study.name


def _check_study_folder(out: Path, study: Study) -> None:
    """An existing results folder is reused, unless it belongs to another study."""
    if out.exists() and not out.is_dir():
        raise CaseError(f"{out}: exists and is not a folder")
    marker = out / "study.resolved.yaml"
    if marker.is_file():
        try:
            other = (yaml.safe_load(marker.read_text(encoding="utf-8")) or {}).get("name")
        except (yaml.YAMLError, OSError, AttributeError):
            other = None
        if other is not None and other != study.name:
            raise CaseError(f"{out}: holds the results of study '{other}', not '{study.name}' "
                            f"(choose another --out)")


def _resolved_document(study: Study, tasks: list[Task]) -> dict:
    doc = dict(study.spec)
    doc["package_version"] = __version__
    doc["base_case_file"] = study.base.source
    doc["tasks"] = len(tasks)
    doc["unique_tasks"] = len({t.key for t in tasks})
    doc["variants"] = [{"label": v["label"], "group": v["group"],
                        "changes": v["changes"], "parameters": v["parameters"]} for v in study.variants]
    doc["base_case"] = study.base.resolved()
    return _plain(doc)


class _Store:
    """The ``tasks/`` folder: one JSON file per finished task."""

    def __init__(self, folder: Path):
        self.folder = folder
        folder.mkdir(parents=True, exist_ok=True)

    def path(self, key: str, error: bool = False) -> Path:
        return self.folder / (f"{key}.error.json" if error else f"{key}.json")

    def load(self, key: str) -> dict | None:
        p = self.path(key)
        if not p.is_file():
            return None
        try:
            record = json.loads(p.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            log.warning("%s: unreadable task record, computing it again", p)
            return None
        if not isinstance(record, dict) or not isinstance(record.get("metrics"), dict):
            log.warning("%s: incomplete task record, computing it again", p)
            return None
        return record

    def save(self, key: str, record: dict, error: bool = False) -> None:
        write_text_atomic(self.path(key, error), json.dumps(record, indent=1, sort_keys=False) + "\n")
        if not error:
            try:
                self.path(key, error=True).unlink()
            except FileNotFoundError:
                pass


# -- executors ------------------------------------------------------------------------------
OnResult = Callable[[Task, "dict | None", "str | None", str], None]


def _run_in_process(study: Study, tasks: list[Task], on_result: OnResult) -> None:
    for task in tasks:
        try:
            metrics = run_task(*study.task_args(task))
        except TaskError as exc:
            on_result(task, None, exc.message, exc.traceback_text)
        else:
            on_result(task, metrics, None, "")


def _mp_context():
    """fork on Linux (no main-module guard needed in user scripts, instant start;
    the pool is started before any progress-bar thread), else the platform default."""
    if sys.platform.startswith("linux") and "fork" in multiprocessing.get_all_start_methods():
        return multiprocessing.get_context("fork")
    return multiprocessing.get_context()


def _stop_pool(executor, futures) -> None:
    """Cancel what has not started, and end the worker processes (their running tasks
    are lost and computed on the next run)."""
    for fut in futures:
        fut.cancel()
    processes = list((getattr(executor, "_processes", None) or {}).values())  # before shutdown clears it
    terminate = getattr(executor, "terminate_workers", None)  # Python >= 3.14
    if terminate is not None:
        try:
            terminate()
        except Exception:  # pragma: no cover
            pass
    for proc in processes:
        try:
            proc.terminate()
        except Exception:  # pragma: no cover - already gone
            pass
    executor.shutdown(wait=False, cancel_futures=True)


def _error_of(exc: BaseException) -> tuple[str, str]:
    if isinstance(exc, TaskError):
        return exc.message, exc.traceback_text
    return f"{type(exc).__name__}: {exc}", "".join(traceback.format_exception(exc))


def _pool_round(study: Study, tasks: list[Task], on_result: OnResult, workers: int,
                on_started: Callable[[], None]) -> tuple[set[str], bool]:
    """Run tasks in one process pool; return the keys finished and whether the pool
    broke (a worker process died: crash, out of memory, killed)."""
    from concurrent.futures import ProcessPoolExecutor, as_completed
    from concurrent.futures.process import BrokenProcessPool

    executor = ProcessPoolExecutor(max_workers=workers, mp_context=_mp_context(), initializer=_init_worker,
                                   initargs=(os.getpid(),))
    futures: dict = {}
    finished: set[str] = set()
    broken = False
    try:
        for task in tasks:
            futures[executor.submit(run_task, *study.task_args(task))] = task
        on_started()
        for fut in as_completed(futures):
            task = futures[fut]
            exc = fut.exception()
            if isinstance(exc, BrokenProcessPool):
                broken = True
                continue
            if exc is None:
                on_result(task, fut.result(), None, "")
            else:
                on_result(task, None, *_error_of(exc))
            finished.add(task.key)
    except BaseException:
        _stop_pool(executor, futures)
        raise
    executor.shutdown(wait=True)
    return finished, broken


def _run_pool(study: Study, tasks: list[Task], on_result: OnResult, workers: int,
              on_started: Callable[[], None] = lambda: None) -> None:
    """Run tasks on local worker processes.

    If a worker process dies, the tasks not finished are run again in a new pool;
    when a round makes no progress, the first remaining task is run alone, and
    recorded as failed if its process dies again.
    """
    remaining = list(tasks)
    started = False

    def started_once():
        nonlocal started
        if not started:
            started = True
            on_started()

    while remaining:
        finished, broken = _pool_round(study, remaining, on_result, min(workers, len(remaining)), started_once)
        remaining = [t for t in remaining if t.key not in finished]
        if not broken or not remaining:
            continue
        log.warning("a worker process died; %d tasks to run again", len(remaining))
        if finished:
            continue
        suspect = remaining[0]
        alone, broken = _pool_round(study, [suspect], on_result, 1, started_once)
        if broken and not alone:
            on_result(suspect, None, "WorkerDied: the worker process running this task died "
                      "(crash in the solver, or out of memory)", "")
        remaining = remaining[1:]


def _dask_client(scheduler):
    try:
        import distributed
    except ImportError as exc:
        raise CaseError(f"--scheduler {scheduler}: running on a Dask cluster needs Dask distributed, "
                        f"which is not installed (pip install 'monorail-exu[dask]')") from exc
    if hasattr(scheduler, "submit"):
        return distributed, scheduler, False
    try:
        client = distributed.Client(scheduler, set_as_default=False, timeout=30)
    except (OSError, TimeoutError, ValueError) as exc:
        raise CaseError(f"--scheduler {scheduler}: cannot connect to the Dask scheduler ({exc})") from None
    return distributed, client, True


def _run_dask(study: Study, tasks: list[Task], on_result: OnResult, scheduler) -> None:
    distributed, client, own = _dask_client(scheduler)
    futures: dict = {}
    try:
        for task in tasks:
            fut = client.submit(run_task, *study.task_args(task), pure=False, retries=0)
            futures[fut] = task
        for fut in distributed.as_completed(list(futures), loop=client.loop):
            task = futures[fut]
            try:
                metrics = fut.result()
            except Exception as exc:  # the worker's exception, re-raised here
                on_result(task, None, *_error_of(exc))
            else:
                on_result(task, metrics, None, "")
            fut.release()
    except BaseException:
        try:
            client.cancel(list(futures))
        except Exception:  # pragma: no cover
            pass
        raise
    finally:
        if own:
            client.close()


def _cpu_count() -> int:
    try:
        return len(os.sched_getaffinity(0)) or 1
    except AttributeError:  # pragma: no cover - not on Linux
        return os.cpu_count() or 1


# -- running a study --------------------------------------------------------------------------
def run_study(study: Study, out: str | Path | None = None, workers: int | None = None,
              scheduler: Any = None, progress: bool = True,
              plot_metrics: Sequence[str] | None = None) -> StudyResult:
    """Run every task of a study that has not been computed yet; write the results.

    Finished tasks are stored one by one in ``<out>/tasks/<key>.json``; a task found
    there is not computed again, so an interrupted study resumes where it stopped
    and a changed study computes only its new tasks. A task that fails is recorded
    in ``<out>/tasks/<key>.error.json``, reported in the ``error`` column and in
    :attr:`StudyResult.failed`, does not stop the others, and is retried on the
    next run.

    Parameters
    ----------
    study : Study
        From :func:`load_study` or :meth:`Study.from_cases`.
    out : path, optional
        Results folder (default ``results/<study name>/``); an existing folder of the
        same study is reused. It receives ``tasks/``, ``study.csv`` (rewritten after
        every 10 finished tasks and at the end), ``study.resolved.yaml`` and
        ``plots/``.
    workers : int, optional
        Local worker processes (default: all cores); 1 runs in this process.
    scheduler : str or distributed.Client, optional
        Address of a Dask distributed scheduler (``tcp://host:8786``) or a client:
        the tasks run on that cluster instead of local processes. Needs the ``dask``
        extra.
    progress : bool
        Progress bar (tasks done / total, rate, remaining time) on stderr.
    plot_metrics : sequence of str, optional
        Metrics plotted against each one-at-a-time key (default
        :data:`monorail_exu.studies.plots.DEFAULT_METRICS`); empty: no plots.

    Returns
    -------
    StudyResult

    Raises
    ------
    CaseError
        Bad arguments, an unavailable mode or scheduler, a folder of another study.
    KeyboardInterrupt
        Re-raised after pending tasks are cancelled; every finished task is kept.
    """
    from tqdm.auto import tqdm

    t0 = time.perf_counter()
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise CaseError(f"--workers: expected a whole number of at least 1 (got {workers!r})")
    if study.mode == "linear":
        import importlib.util

        if importlib.util.find_spec("monorail_exu.linear.path") is None:
            raise CaseError(f"{study.source}: mode: 'linear' needs monorail_exu.linear.path, "
                            f"which is not available in this installation")
    out = Path(out) if out is not None else default_study_out(study)
    _check_study_folder(out, study)
    out.mkdir(parents=True, exist_ok=True)
    store = _Store(out / "tasks")

    tasks = study.tasks()
    write_text_atomic(out / "study.resolved.yaml",
                      yaml.safe_dump(_resolved_document(study, tasks), sort_keys=False, allow_unicode=True))

    records: dict[str, dict] = {}
    errors: dict[str, dict] = {}
    first_task: dict[str, Task] = {}
    for t in tasks:
        first_task.setdefault(t.key, t)
        if t.key not in records:
            rec = store.load(t.key)
            if rec is not None:
                records[t.key] = rec
    pending = [first_task[k] for k in first_task if k not in records]
    reused = len(first_task) - len(pending)
    log.info("study %s: %d tasks (%d unique), %d found in %s, %d to compute", study.name, len(tasks),
             len(first_task), reused, store.folder, len(pending))

    def write_csv() -> None:
        current = rows()
        write_text_atomic(out / "study.csv", rows_to_csv(current, table_columns(study, current)))

    def rows() -> list[dict]:
        result = []
        for t in tasks:
            rec, err = records.get(t.key), errors.get(t.key)
            if rec is None and err is None:
                continue
            variant = study.variants[t.variant]
            row = {"variant": variant["label"], "group": variant["group"], **variant["parameters"],
                   "speed_kmh": t.speed_kmh}
            if rec is not None:
                row.update(rec["metrics"])
            row["error"] = "" if rec is not None else (err["error"] or "failed").splitlines()[0]
            row["task"] = t.key
            result.append(row)
        return result

    finished = 0
    bar = None

    def open_bar() -> None:
        nonlocal bar
        if bar is None:
            bar = tqdm(total=len(pending), unit="task", desc=study.name, file=sys.stderr,
                       disable=not progress, dynamic_ncols=True, smoothing=0.05)

    def on_result(task: Task, metrics: dict | None, error: str | None, tb: str) -> None:
        nonlocal finished
        open_bar()
        variant = study.variants[task.variant]
        record = {"key": task.key, "study": study.name, "variant": variant["label"],
                  "changes": variant["changes"], "parameters": variant["parameters"],
                  "speed_kmh": task.speed_kmh, "mode": study.mode, "package_version": __version__,
                  "finished": time.strftime("%Y-%m-%dT%H:%M:%S%z")}
        if metrics is not None:
            record["metrics"] = metrics
            store.save(task.key, record)
            records[task.key] = record
        else:
            record["error"] = error
            record["traceback"] = tb
            store.save(task.key, record, error=True)
            errors[task.key] = record
            log.warning("study %s: task %s at %g km/h failed: %s", study.name, variant["label"],
                        task.speed_kmh, error.splitlines()[0] if error else "")
            bar.set_postfix_str(f"{len(errors)} failed")
        finished += 1
        bar.update(1)
        if finished % CSV_EVERY == 0:
            write_csv()

    n_workers = workers if workers is not None else _cpu_count()
    try:
        if not pending:
            pass
        elif scheduler is not None:
            open_bar()
            _run_dask(study, pending, on_result, scheduler)
        elif n_workers == 1 or len(pending) == 1:
            open_bar()
            _run_in_process(study, pending, on_result)
        else:
            # the pool's processes are forked before the progress bar's thread exists
            _run_pool(study, pending, on_result, min(n_workers, len(pending)), open_bar)
    except BaseException as exc:
        if bar is not None:
            bar.close()
        try:
            write_csv()
        except Exception:  # pragma: no cover - e.g. the disk is full; the tasks are kept
            log.exception("could not write %s", out / "study.csv")
        if isinstance(exc, KeyboardInterrupt):
            log.warning("study %s interrupted: %d of %d tasks finished are kept in %s", study.name,
                        len(records), len(first_task), store.folder)
        raise
    if bar is not None:
        bar.close()

    all_rows = rows()
    write_csv()
    result = StudyResult(study, all_rows, [], out, computed=finished, reused=reused,
                         wall_s=time.perf_counter() - t0)
    result.failed = [{"variant": r["variant"], "speed_kmh": r["speed_kmh"], "task": r["task"],
                      "error": errors[r["task"]]["error"]} for r in all_rows if r["error"]]
    from monorail_exu.studies.plots import DEFAULT_METRICS, write_study_plots

    metrics_to_plot = list(DEFAULT_METRICS if plot_metrics is None else plot_metrics)
    if metrics_to_plot and study.one_at_a_time_keys:
        write_study_plots(all_rows, study.one_at_a_time_keys, out / "plots", metrics_to_plot)
    if result.failed:
        log.warning("study %s: %d of %d tasks failed", study.name, len(result.failed), len(all_rows))
    result.wall_s = time.perf_counter() - t0
    return result


# -- command line ------------------------------------------------------------------------------
def add_study_parser(subparsers) -> None:
    """Add ``monorail-exu study STUDY.yaml [--out DIR] [--workers N] [--scheduler ADDRESS] [--quiet]``."""
    p = subparsers.add_parser("study", help="run a parameter study (resumable; parallel on all cores)",
                              description="Run every variant of a study file at every speed. Finished tasks "
                                          "are kept in OUT/tasks: rerun the same command to resume.")
    p.add_argument("study", help="study file (format: monorail-study/1)")
    p.add_argument("--out", help="results folder (default results/<study name>/; reused to resume)")
    p.add_argument("--workers", type=int, metavar="N", help="local worker processes (default: all cores)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="run on an existing Dask cluster, e.g. tcp://10.0.0.5:8786 (needs monorail-exu[dask])")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=study_command)


def study_command(args) -> int:
    """``monorail-exu study``: run a study, print a summary; exit 1 if a task failed."""
    study = load_study(args.study)
    out = Path(args.out) if args.out else default_study_out(study)
    try:
        result = run_study(study, out=out, workers=args.workers, scheduler=args.scheduler,
                           progress=not args.quiet)
    except KeyboardInterrupt:
        print(f"interrupted; finished tasks are kept in {out / 'tasks'} "
              f"(run the same command again to resume)", file=sys.stderr)
        return 130
    n = len(result.rows)
    print(f"{study.name}: {n} tasks ({len(study.variants)} variants x {len(study.speeds_kmh)} speeds), "
          f"{result.computed} computed, {result.reused} reused, {len(result.failed)} failed, "
          f"{result.wall_s:.1f} s")
    print(f"results written to {result.out} (study.csv, plots/)")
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
