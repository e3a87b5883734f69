"""Running-safety and severity outputs of a short run: metrics.json's ``safety`` block and
the study columns (time and linear mode)."""
from __future__ import annotations

import csv
import json
import textwrap
from pathlib import Path

import numpy as np
import pytest

from monorail_exu.analysis.running_safety import lowpass_gain
from monorail_exu.config.case import load_case
from monorail_exu.simulation.run import run_case
from monorail_exu.studies import load_study, run_study

ROOT = Path(__file__).resolve().parents[2]
CASE = ROOT / "cases" / "chongqing_oor.yaml"
SHORT = {"run.speeds_kmh": [60], "run.duration_s": 10.0, "run.run_in_s": 4.0, "output.forces": True}
SAFETY_KEYS = {"driving_tyre_load_ratio_max", "driving_tyre_load_ratio_p9985", "load_transfer_ratio_max",
               "guide_tyre_force_min_n", "guide_tyre_force_max_n", "stabilizing_tyre_force_min_n",
               "stabilizing_tyre_force_max_n", "tyre_unloaded_s"}
VERTICAL = ("carbody_front_z", "carbody_centre_z", "carbody_rear_z")


@pytest.fixture(scope="module")
def oor_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("safety") / "out"
    result = run_case(load_case(CASE, SHORT), out=out)
    return result, json.loads((out / "metrics.json").read_text())


def test_metrics_json_has_the_safety_block(oor_run):
    result, metrics = oor_run
    safety = metrics["runs"]["run_60kmh.csv"]["safety"]
    assert set(safety) == SAFETY_KEYS | {"sperling_line_share"}
    # the case file: at 6 mm and 60 km/h "the driving tyres' load swings by about half"
    assert 0.4 < safety["driving_tyre_load_ratio_max"] < 0.6
    assert 0.9 * safety["driving_tyre_load_ratio_max"] < safety["driving_tyre_load_ratio_p9985"] \
        <= safety["driving_tyre_load_ratio_max"]
    assert safety["tyre_unloaded_s"] == 0.0
    assert 0.0 <= safety["load_transfer_ratio_max"] < 0.1      # in-phase runout loads both sides alike
    preload = 5000.0                                           # guide and stabilizing tyres of the data sheet
    for kind in ("guide", "stabilizing"):
        assert 0 < safety[f"{kind}_tyre_force_min_n"] < preload < safety[f"{kind}_tyre_force_max_n"] < 2 * preload
    # the line (v / C = 5.6 Hz) passes the 20 Hz filter: the filtered maximum is close to the
    # maximum of the unfiltered forces at the output rate
    forces = result.runs[0].forces
    q0 = 41692.5
    raw = max(np.max(np.abs(v - q0)) / q0 for k, v in forces.items() if k.startswith("driving_"))
    assert safety["driving_tyre_load_ratio_max"] == pytest.approx(raw, rel=0.05)
    assert lowpass_gain(5.6, 500.0) > 0.999
    # the out-of-round line dominates the vertical index at 6 mm
    assert set(safety["sperling_line_share"]) == set(VERTICAL)
    assert all(0.9 < s <= 1.0 for s in safety["sperling_line_share"].values())


def test_round_wheels_have_a_small_line_share_and_load_ratio(tmp_path):
    case = load_case(CASE, {**SHORT, "wheels.out_of_round": []})
    safety = run_case(case, out=tmp_path / "out").metrics["runs"]["run_60kmh.csv"]["safety"]
    assert safety["driving_tyre_load_ratio_max"] < 0.1
    assert all(s < 0.5 for s in safety["sperling_line_share"].values())


STUDY = """\
format: monorail-study/1
name: safety_columns
mode: {mode}
base: {base}
changes: {{run.duration_s: 10, run.run_in_s: 2}}
speeds_kmh: [60]
one_at_a_time:
  scale.car_body.mass: [1.0]
"""


@pytest.mark.parametrize("mode", ["time", "linear"])
def test_study_csv_has_the_columns(tmp_path, mode):
    path = tmp_path / "s.yaml"
    path.write_text(textwrap.dedent(STUDY.format(mode=mode, base=CASE)), encoding="utf-8")
    result = run_study(load_study(path), out=tmp_path / "out", workers=1, progress=False)
    with open(tmp_path / "out" / "study.csv", newline="") as f:
        row = next(csv.DictReader(f))
    shares = {f"{ch}.sperling_line_share" for ch in VERTICAL}
    assert shares <= set(row)
    assert all(0.9 < float(row[k]) <= 1.0 for k in shares)
    if mode == "time":
        assert SAFETY_KEYS <= set(row)
        assert 0.4 < float(row["driving_tyre_load_ratio_max"]) < 0.6
    else:                                                      # not computed by the linear path
        assert not SAFETY_KEYS & set(row)
    assert result.failed == []
