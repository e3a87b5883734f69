"""Shared fixtures. Exudyn is a hard requirement: a missing Exudyn fails the suite."""
from __future__ import annotations

import textwrap
from pathlib import Path

import exudyn  # noqa: F401  (ImportError here fails every test: never skipped)
import pytest

ROOT = Path(__file__).resolve().parents[1]
CASES = ROOT / "cases"


@pytest.fixture
def cases_dir() -> Path:
    return CASES


def short(changes: dict | None = None, speeds=(60.0,), duration=10.0, run_in=3.0) -> dict:
    """Changes that turn any case into a short run."""
    out = {"run.speeds_kmh": list(speeds), "run.duration_s": duration, "run.run_in_s": run_in}
    out.update(changes or {})
    return out


#: The base case of the study tests.
STUDY_BASE = CASES / "chongqing_oor.yaml"

#: A tiny study: two car-body masses at two speeds, 10 s records.
TINY_STUDY = f"""\
format: monorail-study/1
name: tiny
base: {STUDY_BASE}
changes: {{run.duration_s: 10, run.run_in_s: 2}}
speeds_kmh: [40, 60]
one_at_a_time:
  scale.car_body.mass: [0.8, 1.2]
"""


def write_study(folder: Path, text: str, name: str = "study.yaml") -> Path:
    """Write a study file (dedented) into ``folder``."""
    path = folder / name
    path.write_text(textwrap.dedent(text), encoding="utf-8")
    return path
