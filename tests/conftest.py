"""Shared fixtures. Exudyn is a hard requirement: a missing Exudyn fails the suite."""
from __future__ import annotations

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
