"""Regression: the main case's metrics at 60 km/h against stored values.

The stored values come from this model as committed; a physics change that moves them
must say so and regenerate them (``python tests/regression/test_main_case.py``).
Tolerance 1e-3 relative: runs are bit-identical on one machine, and BLAS or compiler
differences between machines stay far below it.
"""
import json
import sys
from pathlib import Path

import pytest

from monorail_exu.config.case import load_case
from monorail_exu.simulation.metrics import flat_metrics
from monorail_exu.simulation.run import simulate_run

HERE = Path(__file__).parent
STORED = HERE / "main_case_60kmh.json"
CASE = HERE.parents[1] / "cases" / "chongqing_oor.yaml"


def compute() -> dict:
    case = load_case(CASE, {"run.speeds_kmh": [60], "run.duration_s": 10.0, "run.run_in_s": 4.0})
    result = simulate_run(case, 60.0)
    out = flat_metrics(result.response, result.rolling_circumference_m)
    low = min(f.min() for k, f in result.forces.items() if k.startswith("driving_"))
    out["min_driving_normal_force"] = float(low)
    return out


def test_main_case_metrics_unchanged():
    stored = json.loads(STORED.read_text())
    now = compute()
    assert set(now) == set(stored)
    for key, value in stored.items():
        assert now[key] == pytest.approx(value, rel=1e-3, abs=1e-9), key


if __name__ == "__main__":
    STORED.write_text(json.dumps(compute(), indent=2) + "\n")
    sys.exit(0)
