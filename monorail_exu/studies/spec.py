"""The study file (``format: monorail-study/1``): its schema, and :func:`load_study`, which validates it.

A study runs many variants of a case at many speeds. A study file names a base
case, dotted changes applied to every variant, the speeds, and the variants: keys
varied ``one_at_a_time`` (each alone, the others at the base value) and/or a
full-factorial ``grid``::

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
    figures: [curve_tyre_forces]   # optional: figures of the study's own (studies/figures.py):
                                   # curve_tyre_forces, guideway_speed

Dotted keys follow :mod:`monorail_exu.config.keys`: keys under
``scale.`` and ``overrides.`` are vehicle parameters (as in the vehicle file), all
other keys are case keys, where list entries are addressed with an index
(``wheels.out_of_round[0].amplitude_mm``); a key without an index such as
``wheels.out_of_round`` takes a whole list as its value. The file and every
variant are validated before anything runs, and every problem is reported at
once, one line each, as ``study.yaml: one_at_a_time.scale.car_body.mas: unknown
vehicle parameter 'mas' (did you mean 'scale.car_body.mass'?)``.

Write large numbers with a decimal point (``1.0e5``, not ``1e5``): YAML 1.1, which
PyYAML reads, takes ``1e5`` for a string.
"""
from __future__ import annotations

import logging
import typing
from pathlib import Path
from typing import Any, Literal

from pydantic import Field

from monorail_exu.config.case import CASE_FORMAT, Case, load_case
from monorail_exu.config.plausibility import case_slips
from monorail_exu.config.schema import Strict, read_yaml, validate_model
from monorail_exu.errors import CaseError
from monorail_exu.studies.study import STUDY_FORMAT, Study
from monorail_exu.studies.variants import (
    build_variant,
    check_key,
    plan_variants,
    unique_labels,
    value_of,
)

log = logging.getLogger(__name__)

#: Sections of a study file whose keys are dotted case or vehicle keys.
KEY_SECTIONS = ("changes", "one_at_a_time", "grid")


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
    figures: list[Literal["curve_tyre_forces", "guideway_speed"]] = Field(default_factory=list)


def _lines(exc: CaseError) -> list[str]:
    return str(exc).splitlines()


def _load_base(ref: Any, path: Path) -> Case:
    """The base case named by the study file's ``base`` (relative to the study file)."""
    base_path = Path(ref)
    if not base_path.is_absolute():
        base_path = path.parent / base_path
    if not base_path.is_file():
        raise CaseError(f"{path}: base: case file '{ref}' not found (looked for {base_path})")
    base = load_case(base_path)
    if base.to_dict().get("format") != CASE_FORMAT:  # pragma: no cover - load_case checks it
        raise CaseError(f"{path}: base: not a case file")
    return base


def _key_problems(data: dict, base: Case, src: str) -> tuple[list[str], set[tuple[str, Any]]]:
    """One line per key of ``changes`` / ``one_at_a_time`` / ``grid`` that names nothing,
    and the (section, key) pairs of those keys."""
    from monorail_exu.config.vehicle import vehicle_data

    problems, bad = [], set()
    vehicle_raw = None
    for section in KEY_SECTIONS:
        mapping = data.get(section)
        if not isinstance(mapping, dict):
            continue
        for key in mapping:
            where = f"{src}: {section}.{key}"
            try:
                if not isinstance(key, str):
                    raise CaseError(f"{where}: not a dotted key (a {type(key).__name__})")
                if vehicle_raw is None and key.startswith(("scale.", "overrides.")):
                    vehicle_raw, _ = vehicle_data(base.model.vehicle, base.folder, base.source)
                check_key(key, base, where, vehicle_raw)
            except CaseError as exc:
                problems += _lines(exc)
                bad.add((section, key))
    return problems, bad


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
        Every problem found, one line each, ``file: key.path: problem``, with a
        did-you-mean suggestion for unknown keys: those of the file's schema, of the
        base case, of the keys of ``changes`` / ``one_at_a_time`` / ``grid``, then of
        the variants built from them; nothing has run.
    """
    path = Path(path)
    src = str(path)
    data = read_yaml(path)
    fmt = data.get("format")
    if fmt != STUDY_FORMAT:
        raise CaseError(f"{src}: format: expected '{STUDY_FORMAT}' (got {fmt!r})")

    problems: list[str] = []
    spec: StudyModel | None = None
    try:
        spec = validate_model(StudyModel, data, src)
    except CaseError as exc:
        problems += _lines(exc)
    base: Case | None = None
    if isinstance(data.get("base"), str):
        try:
            base = _load_base(data["base"], path)
        except CaseError as exc:
            problems += _lines(exc)
    bad_keys: set[tuple[str, Any]] = set()
    if base is not None:
        key_problems, bad_keys = _key_problems(data, base, src)
        problems += key_problems
    if spec is None or base is None:
        raise CaseError("\n".join(problems))

    def good(section: str) -> dict:
        """A section without its keys that name nothing (the variants are still tried)."""
        return {k: v for k, v in getattr(spec, section).items() if (section, k) not in bad_keys}

    changes_ok, one_ok, grid_ok = good("changes"), good("one_at_a_time"), good("grid")

    if base.run.varying_speed:
        raise CaseError(f"{src}: base: the case has run.speed_profile; a study runs constant speeds")
    speeds = [float(s) for s in (spec.speeds_kmh or base.run.speeds_kmh)]
    raw = base.to_dict()
    raw.setdefault("name", base.name)
    raw.setdefault("run", {})["speeds_kmh"] = speeds

    def add(lines: list[str]) -> None:
        problems.extend(line for line in lines if line not in problems)

    # the common changes alone: their problems reported once, as changes.<key>
    common: list[str] = []
    try:
        build_variant(raw, changes_ok, {}, src, base.folder, None)
    except CaseError as exc:
        common = _lines(exc)
        add(common)
    # with the common changes refused, the variants are tried without them: their own problems show
    applied = {} if common else changes_ok
    plans = plan_variants(one_ok, grid_ok)
    cases, variants = [], []
    for (_, group, changes), label in zip(plans, unique_labels([p[0] for p in plans])):
        try:
            case = build_variant(raw, applied, changes, src, base.folder, label)
        except CaseError as exc:
            marker = f"{src}: variant '{label}': "  # a problem of the common changes, already told
            add([line for line in _lines(exc)
                 if not (line.startswith(marker) and f"{src}: {line[len(marker):]}" in common)])
            continue
        cases.append(case)
        variants.append({"label": label, "group": group,
                         "changes": {**spec.changes, **{k: v for k, (v, _) in changes.items()}}})
    problems += _figure_problems(spec, cases, src)
    if problems:
        raise CaseError("\n".join(problems))

    varied = list(spec.one_at_a_time) + [k for k in spec.grid if k not in spec.one_at_a_time]
    for variant, case in zip(variants, cases):
        variant["parameters"] = {k: value_of(case, k) for k in varied}
    for line in variant_slips(base, variants, cases, src):
        log.warning(line)
    resolved_spec = spec.model_dump(mode="json")
    resolved_spec["name"] = spec.name or path.stem
    resolved_spec["speeds_kmh"] = speeds
    return Study(name=spec.name or path.stem, base=base, variants=variants, speeds_kmh=speeds,
                 mode=spec.mode, description=spec.description, source=src, varied_keys=varied,
                 one_at_a_time_keys=list(spec.one_at_a_time), spec=resolved_spec, cases=cases,
                 figures=list(spec.figures))


def variant_slips(base: Case, variants: list[dict], cases: list[Case], src: str) -> list[str]:
    """The user's slips (:func:`~monorail_exu.config.plausibility.case_slips`) that a study's
    variants add to its base case's, one line each, naming the study file and the variant:
    ``study.yaml: variant 'overrides.air_spring.vertical_stiffness=450': air_spring...``."""
    told = set(case_slips(base))
    out = []
    for variant, case in zip(variants, cases):
        for line in case_slips(case):
            if line in told:
                continue
            told.add(line)
            out.append(f"{src}: variant '{variant['label']}': {line.split(': ', 1)[1]}")
    return out


def _figure_problems(spec: StudyModel, cases: list[Case], src: str) -> list[str]:
    """One line per figure of ``figures:`` that the study cannot draw."""
    problems = []
    curved = any(c.route is not None and c.route.steady_curves() for c in cases)
    if "curve_tyre_forces" in spec.figures and not (spec.mode == "time" and curved):
        problems.append(f"{src}: figures: curve_tyre_forces needs mode: time and variants on a curved route "
                        f"(a track.route with a curve)")
    flexible = any(c.track.guideway is not None for c in cases)
    if "guideway_speed" in spec.figures and not (spec.mode == "time" and flexible):
        problems.append(f"{src}: figures: guideway_speed needs mode: time and variants on a flexible guideway "
                        f"(a track.guideway)")
    return problems
