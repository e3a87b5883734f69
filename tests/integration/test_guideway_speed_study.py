"""The guideway-speed study (cases/studies/guideway_speed.yaml) cut down to the rigid beam and the
22 m span at two speeds, set up as the full study sets up its runs: its figure, its table and its
resonance speeds against the hand formulas (f1 = pi / (2 L^2) sqrt(EI / m) of a simply supported
span, v_i = f1 d / i)."""
from __future__ import annotations

import csv
import math

import pytest
import yaml

from monorail_exu.errors import CaseError
from monorail_exu.studies import load_study, run_study
from monorail_exu.studies.guideway_figure import (
    RESONANCE_COLUMNS,
    TABLE_COLUMNS,
    plot_guideway_speed,
    resonance_speeds_kmh,
)
from tests.conftest import CASES
from tests.figures import assert_axes_labelled

#: The Chongqing section (monorail_exu/data/sections/chongqing-pc-22m.yaml): EI N m^2, m kg/m.
EI, MASS = 8.60625e9, 3300.0


def _hand_f1(span_m: float) -> float:
    return math.pi / (2 * span_m**2) * math.sqrt(EI / MASS)


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    full = yaml.safe_load((CASES / "studies" / "guideway_speed.yaml").read_text())
    folder = tmp_path_factory.mktemp("guideway_speed")
    beams = [g for g in full["one_at_a_time"]["track.guideway"] if g is None or g["span_m"] == 22.0]
    cut = {**full, "base": str(CASES / "chongqing_guideway.yaml"), "speeds_kmh": [45, 60],
           "changes": {**full["changes"], "run.duration_s": 10.0}, "one_at_a_time": {"track.guideway": beams}}
    path = folder / "guideway_speed.yaml"
    path.write_text(yaml.safe_dump(cut, sort_keys=False), encoding="utf-8")
    result = run_study(load_study(path), out=folder / "out", workers=1, progress=False)
    return result, folder / "out"


def _table(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def test_the_resonance_speeds_are_the_hand_formula():
    """f1 = 5 Hz, d = 10 m: v_i = 180 / i km/h, i = 3 (60) to 5 (36) inside 20-80 km/h (orders
    up to 5 marked; 9 reaches 20 km/h)."""
    found = resonance_speeds_kmh(5.0, 10.0, 20.0, 80.0)
    assert [i for i, _ in found] == [3, 4, 5]
    assert [v for _, v in found] == pytest.approx([180.0 / i for i in (3, 4, 5)], rel=1e-12)
    assert [i for i, _ in resonance_speeds_kmh(5.0, 10.0, 20.0, 80.0, max_order=9)] == list(range(3, 10))
    assert resonance_speeds_kmh(5.0, 10.0, 61.0, 80.0) == []


def test_the_study_draws_its_figure_with_the_spans_resonances(study):
    result, out = study
    assert result.failed == []
    figure = out / "plots" / "guideway_speed.png"
    assert figure.stat().st_size > 10_000 and figure in result.plots
    resonances = _table(out / "plots" / "guideway_resonance_speeds.csv")
    assert tuple(resonances[0]) == RESONANCE_COLUMNS
    f1 = _hand_f1(22.0)
    # 181.1 / i km/h inside 45-60: i = 4 (45.3); the out-of-round line on the first mode: 3.6 f1 C, 56.1
    assert [(r["kind"], r["i"]) for r in resonances] == [("bogie_spacing", "4"), ("out_of_round_line", "")]
    c = float(_table(out / "study.csv")[0]["rolling_circumference_m"])
    for r in resonances:
        assert float(r["first_vertical_frequency_hz"]) == pytest.approx(f1, rel=1e-5)
        hand = 3.6 * f1 * (9.6 / int(r["i"]) if r["i"] else c)
        assert float(r["speed_kmh"]) == pytest.approx(hand, rel=1e-5)


def test_the_figure_table_holds_the_study_numbers(study):
    result, out = study
    table = _table(out / "plots" / "guideway_speed.csv")
    assert tuple(table[0]) == TABLE_COLUMNS and len(table) == 4
    rows = {(r["variant"], float(r["speed_kmh"])): r for r in _table(out / "study.csv")}
    rigid = [r for r in table if not r["span_m"]]
    flexible = [r for r in table if r["span_m"]]
    assert len(rigid) == len(flexible) == 2
    assert all(r["dynamic_amplification"] == "" for r in rigid)
    for r in table:
        row = rows[(r["variant"], float(r["speed_kmh"]))]
        sperling = max(float(row[f"carbody_{p}_z.sperling"]) for p in ("front", "centre", "rear"))
        assert float(r["carbody_vertical_sperling_max"]) == pytest.approx(sperling, rel=1e-5)
    for r in flexible:
        row = rows[(r["variant"], float(r["speed_kmh"]))]
        assert float(r["dynamic_amplification"]) == pytest.approx(float(row["guideway.dynamic_amplification"]),
                                                                  rel=1e-5)
        assert float(r["dynamic_amplification"]) > 1.0
        assert float(r["deck_vertical_acceleration_max_m_s2"]) > 0.0
    parsed = [{k: (float(v) if v not in ("",) and k != "variant" else (None if v == "" else v))
               for k, v in r.items()} for r in table]
    assert_axes_labelled(plot_guideway_speed(parsed, []))


def test_the_figure_needs_a_flexible_variant(tmp_path):
    full = yaml.safe_load((CASES / "studies" / "guideway_speed.yaml").read_text())
    cut = {**full, "base": str(CASES / "chongqing_oor.yaml"), "one_at_a_time": {"track.seed": [1, 2]}}
    path = tmp_path / "rigid.yaml"
    path.write_text(yaml.safe_dump(cut, sort_keys=False), encoding="utf-8")
    with pytest.raises(CaseError) as err:
        load_study(path)
    lines = str(err.value).splitlines()
    assert lines == [f"{path}: figures: guideway_speed needs mode: time and variants on a flexible guideway "
                     "(a track.guideway)"]
