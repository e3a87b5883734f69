"""Variant expansion: a study file's keys checked, its variants planned and built.

Keys follow :mod:`monorail_exu.config.keys`: keys under ``scale.`` and
``overrides.`` are vehicle parameters (as in the vehicle file), all other keys are
case keys. A variant's case is built from the base case's raw mapping with the
study's ``changes`` and the variant's own changes
(:func:`monorail_exu.config.case.apply_changes`); its problems are attributed to
the places of the study file that caused them (:func:`attribute_errors`).
"""
from __future__ import annotations

import itertools
import json
import re
from pathlib import Path
from typing import Any

from monorail_exu.config.case import Case, apply_changes, check_case_key, split_vehicle_key
from monorail_exu.config.keys import check_data_key, get_key, parse_key
from monorail_exu.errors import CaseError

#: A planned variant: label, group, and per changed key its value and its place in
#: the study file (``one_at_a_time.K[i]``, ``grid.K[i]``).
Plan = tuple[str, str, dict[str, tuple[Any, str]]]

_LINE_RE = re.compile(r"^(?P<path>[^:]+): (?P<msg>.*)$")


# -- keys -------------------------------------------------------------------------------------
def check_key(key: str, base: Case, where: str, vehicle_raw: dict | None = None) -> None:
    """Check that a dotted study key names something of the case or its vehicle.

    Parameters
    ----------
    key : str
    base : Case
        The base case; vehicle keys are looked up in its vehicle file.
    where : str
        Prefix of the error message (``file: section.key``).
    vehicle_raw : dict, optional
        The raw mapping of the base case's vehicle file (read if not given).

    Raises
    ------
    CaseError
        ``where: problem`` with a did-you-mean suggestion.
    """
    parts = parse_key(key, where)
    vehicle_key = split_vehicle_key(key)
    if vehicle_key is not None:
        head, rest = vehicle_key
        if vehicle_raw is None:
            from monorail_exu.config.vehicle import vehicle_data

            vehicle_raw, _ = vehicle_data(base.model.vehicle, base.folder, base.source)
        check_data_key(vehicle_raw, rest, where, hint_prefix=f"{head}.", what="vehicle parameter")
        return
    if parts[:2] == ["run", "speeds_kmh"]:
        raise CaseError(f"{where}: the speeds of a study are its top-level speeds_kmh")
    if parts[0] == "format":
        raise CaseError(f"{where}: the format of the base case cannot be changed")
    check_case_key(key, where)
    apply_changes(base.to_dict(), {key: None}, {key: where})  # its list indices exist in the base case


def value_of(case: Case, key: str) -> Any:
    """The value a dotted study key has in a case (a scale factor, a vehicle
    parameter or a resolved case value; None if unset)."""
    vehicle_key = split_vehicle_key(key)
    if vehicle_key is not None and vehicle_key[0] == "scale":
        return case.model.scale.get(vehicle_key[1], 1.0)
    if vehicle_key is not None:
        return get_key(case.vehicle.model_dump(mode="json"), vehicle_key[1])
    return get_key(case.resolved(), key)


# -- planning ---------------------------------------------------------------------------------
def format_value(v: Any) -> str:
    """A value as it appears in a variant label."""
    if isinstance(v, bool) or v is None:
        return json.dumps(v)
    if isinstance(v, float):
        return f"{v:.6g}"
    if isinstance(v, (int, str)):
        return str(v)
    return json.dumps(v, separators=(",", ":"))


def unique_labels(labels: list[str]) -> list[str]:
    """Labels made unique by a ``#2``, ``#3``, ... suffix on repeats."""
    seen: dict[str, int] = {}
    out = []
    for lab in labels:
        n = seen.get(lab, 0)
        seen[lab] = n + 1
        out.append(lab if n == 0 else f"{lab} #{n + 1}")
    return out


def plan_variants(one_at_a_time: dict[str, list], grid: dict[str, list]) -> list[Plan]:
    """The variants of a study: each one-at-a-time value alone, then the full-factorial
    grid; the base case alone if neither is given."""
    plans: list[Plan] = []
    for key, values in one_at_a_time.items():
        for i, v in enumerate(values):
            plans.append((f"{key}={format_value(v)}", key, {key: (v, f"one_at_a_time.{key}[{i}]")}))
    keys = list(grid)
    if keys:
        for combo in itertools.product(*(list(enumerate(grid[k])) for k in keys)):
            label = ", ".join(f"{k}={format_value(v)}" for k, (_, v) in zip(keys, combo))
            plans.append((label, "grid", {k: (v, f"grid.{k}[{i}]") for k, (i, v) in zip(keys, combo)}))
    if not plans:
        plans.append(("base", "base", {}))
    return plans


# -- building ---------------------------------------------------------------------------------
def build_variant(raw: dict, common: dict[str, Any], changes: dict[str, tuple[Any, str]], src: str,
                  folder: Path, label: str | None) -> Case:
    """The case of one variant: the base mapping with the common changes and its own.

    Parameters
    ----------
    raw : dict
        Raw mapping of the base case (with the study's speeds).
    common : dict
        The study's ``changes`` (key -> value).
    changes : dict
        The variant's changes: key -> (value, place in the study file).
    src : str
        The study file (the source of the case and of its messages).
    folder : Path
        Folder the base case's relative paths are resolved against.
    label : str or None
        The variant's label, for problems that no key explains; None for the
        common changes alone.

    Raises
    ------
    CaseError
        One line per problem, attributed to the place in the study file that
        caused it.
    """
    all_changes = {k: (v, f"changes.{k}") for k, v in common.items()}
    all_changes.update(changes)
    places = {k: p for k, (_, p) in all_changes.items()}
    data = apply_changes(raw, {k: v for k, (v, _) in all_changes.items()},
                         {k: f"{src}: {p}" for k, p in places.items()})
    try:
        return Case(data, src, folder)
    except CaseError as exc:
        raise CaseError("\n".join(attribute_errors(exc, src, places, label))) from None


def attribute_errors(exc: CaseError, src: str, origins: dict[str, str], label: str | None) -> list[str]:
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

