"""Shared helpers for the YAML schemas: strict models, one-line error messages.

Every file the project reads is validated by a pydantic model that forbids unknown
keys. :func:`validate_model` turns pydantic's errors into :class:`CaseError` lines
``file: key.path: problem`` with a did-you-mean suggestion for unknown keys.
"""
from __future__ import annotations

import difflib
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, ValidationError

from monorail_exu.config.keys import format_key
from monorail_exu.errors import CaseError
from monorail_exu.files.text import YamlProblem, decode_utf8, parse_yaml


class Strict(BaseModel):
    """Base model: unknown keys and non-finite numbers (``.inf``, ``.nan``) are errors,
    values are validated on assignment."""

    model_config = ConfigDict(extra="forbid", validate_assignment=True, populate_by_name=True, allow_inf_nan=False)


def _allowed_keys(model: type[BaseModel], loc: tuple) -> list[str]:
    """Field names (and aliases) of the sub-model at ``loc`` (best effort)."""
    current: Any = model
    for part in loc[:-1]:
        if isinstance(part, int) or current is None:
            continue
        fields = getattr(current, "model_fields", None)
        if fields is None or part not in fields:
            # dict or list of models: the annotation's argument
            return []
        annotation = fields[part].annotation
        current = _model_in(annotation)
    fields = getattr(current, "model_fields", None) or {}
    names = []
    for name, info in fields.items():
        names.append(info.alias or name)
    return names


def _model_in(annotation: Any) -> Any:
    """The first BaseModel class inside a (possibly Optional / list) annotation."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    for arg in getattr(annotation, "__args__", ()) or ():
        found = _model_in(arg)
        if found is not None:
            return found
    return None


def format_loc(loc: tuple) -> str:
    """Dotted key path with list indices in brackets: ``runs[1].speed_kmh``."""
    return format_key(loc) or "(top level)"


def error_lines(exc: ValidationError, model: type[BaseModel], source: str) -> list[str]:
    """One readable line per validation problem."""
    lines = []
    for err in exc.errors():
        loc = tuple(p for p in err["loc"] if not (isinstance(p, str) and p.startswith("function-")))
        path = format_loc(loc)
        if err["type"] == "extra_forbidden":
            key = str(loc[-1])
            allowed = _allowed_keys(model, loc)
            hint = difflib.get_close_matches(key, allowed, n=1)
            msg = f"unknown key '{key}'"
            if hint:
                msg += f" (did you mean '{hint[0]}'?)"
            elif allowed:
                msg += f" (expected one of: {', '.join(sorted(allowed))})"
        elif err["type"] == "missing":
            msg = "missing"
        else:
            msg = err["msg"]
            if msg.startswith("Value error, "):
                msg = msg[len("Value error, "):]
            if "input" in err and err["type"] not in ("model_type",):
                value = err["input"]
                if not isinstance(value, (dict, list)):
                    msg += f" (got {value!r})"
        lines.append(f"{source}: {path}: {msg}")
    return lines


def validate_model(model: type[BaseModel], data: Any, source: str):
    """Validate ``data`` against ``model``; raise CaseError listing every problem."""
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        raise CaseError("\n".join(error_lines(exc, model, source))) from None


def read_yaml(path: str | Path) -> dict:
    """Read a YAML mapping (UTF-8, no duplicate keys); any problem is a one-line CaseError."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise CaseError(f"{path}: file not found") from None
    except OSError as exc:
        raise CaseError(f"{path}: cannot read ({exc.strerror})") from None
    text = decode_utf8(data, str(path), CaseError)
    try:
        data = parse_yaml(text)
    except YamlProblem as exc:
        where = f"line {exc.line}, column {exc.column}: " if exc.line is not None else ""
        kind = "" if exc.duplicate else "YAML syntax error: "
        raise CaseError(f"{path}: {where}{kind}{exc.problem}") from None
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise CaseError(f"{path}: expected a mapping of keys at the top level")
    return data
