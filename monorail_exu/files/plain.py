"""Plain values: results as JSON and YAML.

:func:`plain` turns what the toolkit computes (numpy scalars and arrays, tuples,
paths, nested mappings) into the plain Python values JSON and YAML hold. One rule
for both formats:

- numpy scalars become ``int`` / ``float`` / ``bool``, arrays and tuples become lists;
- mapping keys become strings, paths become strings;
- a non-finite number (NaN, +-inf) becomes ``None``: ``null`` in JSON and YAML
  (JSON has no NaN; a missing value reads back as missing in both formats).

:func:`write_json` and :func:`write_yaml` write plain values atomically
(:mod:`monorail_exu.files.atomic`).
"""
from __future__ import annotations

import json
import math
import os
from pathlib import PurePath
from typing import Any

import numpy as np
import yaml

from monorail_exu.files.atomic import atomic_write_text

__all__ = ["json_text", "plain", "write_json", "write_yaml", "yaml_text"]


def plain(value: Any) -> Any:
    """``value`` as plain JSON / YAML data (see the module docstring for the rule)."""
    if isinstance(value, dict):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return plain(value.tolist())
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, PurePath):
        return str(value)
    return value


def json_text(data: Any, indent: int | None = 2) -> str:
    """JSON text of ``plain(data)`` (keys in their order, no trailing newline)."""
    return json.dumps(plain(data), indent=indent, allow_nan=False)


def yaml_text(data: Any) -> str:
    """YAML text of ``plain(data)`` (block style, keys in their order, UTF-8 as is)."""
    return yaml.safe_dump(plain(data), sort_keys=False, allow_unicode=True)


def write_json(path: str | os.PathLike, data: Any) -> None:
    """Write ``data`` as JSON (indent 2, final newline), atomically."""
    atomic_write_text(path, json_text(data) + "\n")


def write_yaml(path: str | os.PathLike, data: Any) -> None:
    """Write ``data`` as YAML, atomically."""
    atomic_write_text(path, yaml_text(data))
