"""User slips warn: one ``warning:`` line naming the key, the run goes on."""
from __future__ import annotations

import logging
import math

import pytest

from monorail_exu.cli.main import main
from monorail_exu.config.case import load_case
from monorail_exu.config.plausibility import (
    AIR_SPRING_DEFLECTION_M,
    SMALL_AMPLITUDE_MM,
    TYRE_DEFLECTION_SHARE,
    case_slips,
    vehicle_slips,
)
from monorail_exu.config.vehicle import known_vehicles, load_vehicle
from tests.conftest import CASES

CASE = CASES / "chongqing_oor.yaml"
LABEL = f"{CASE} (vehicle chongqing-l2)"


def warnings_of(changes: dict, caplog) -> list[str]:
    caplog.clear()
    with caplog.at_level(logging.WARNING, logger="monorail_exu"):
        load_case(CASE, changes)
    return [r.getMessage() for r in caplog.records]


def test_shipped_cases_and_the_reference_vehicle_do_not_warn(caplog):
    for path in sorted(CASES.glob("*.yaml")):
        with caplog.at_level(logging.WARNING, logger="monorail_exu"):
            case = load_case(path)
        assert case_slips(case) == [] and not caplog.records, path
    assert vehicle_slips(load_vehicle(), "v") == []


@pytest.mark.parametrize("factor", [0.2, 2.0])
@pytest.mark.parametrize("key", ["car_body.mass", "bogie.mass", "air_spring.vertical_stiffness"])
def test_the_fig14_sweep_extremes_do_not_warn(key, factor, caplog):
    assert warnings_of({f"scale.{key}": factor}, caplog) == []


def test_air_spring_stiffness_in_the_wrong_unit_warns_once_naming_the_key(caplog):
    [line] = warnings_of({"overrides.air_spring.vertical_stiffness": 450.0}, caplog)[:1]
    lines = warnings_of({"overrides.air_spring.vertical_stiffness": 450.0}, caplog)
    assert line == (f"{LABEL}: air_spring.vertical_stiffness: 450 is 1/889 of the reference data sheet's 400000 "
                    "(chongqing-l2), more than 10x off: a unit slip?")
    # and its static deflection under a quarter of the car body: 56.4 kN / 450 N/m
    deflection = 23000 * 9.81 / 4 / 450.0
    assert len(lines) == 2 and lines[1].startswith(
        f"{LABEL}: air_spring.vertical_stiffness: static deflection {deflection:.4g} m under the car body's weight")
    assert f"outside the plausible {AIR_SPRING_DEFLECTION_M[0]:g}-{AIR_SPRING_DEFLECTION_M[1]:g} m" in lines[1]


def test_car_body_mass_in_tonnes_warns(caplog):
    lines = warnings_of({"overrides.car_body.mass": 25.0}, caplog)
    assert lines[0] == (f"{LABEL}: car_body.mass: 25 is 1/920 of the reference data sheet's 23000 (chongqing-l2), "
                        "more than 10x off: a unit slip?")
    bounce = math.sqrt(400000.0 / (25.0 / 4)) / (2 * math.pi)       # sqrt(k / m) per spring
    assert any(f"a car-body bounce of {bounce:.3g} Hz" in line for line in lines)


def test_every_numeric_leaf_is_compared_lists_included(caplog):
    lines = warnings_of({"scale.car_body.inertia[1]": 11.0, "overrides.driving_tyre.friction": [0.05, 0.8]}, caplog)
    assert any(line.startswith(f"{LABEL}: car_body.inertia[1]: 5.28e+06 is 11 times") for line in lines)
    assert any(line.startswith(f"{LABEL}: driving_tyre.friction[0]: 0.05 is 1/12 of") for line in lines)


def test_zeros_and_sensor_positions_are_not_slips(caplog):
    assert warnings_of({"overrides.air_spring.lateral_damping": 0.0,
                        "overrides.sensors.carbody_front": [0.3, 0.0, 1.13]}, caplog) == []


def test_a_stiff_tyre_warns_below_its_plausible_deflection(caplog):
    stiffness = 41692.5 / (0.5 * TYRE_DEFLECTION_SHARE[0] * 0.503)    # half the lowest plausible share
    lines = warnings_of({"overrides.driving_tyre.vertical_stiffness": stiffness}, caplog)
    assert len(lines) == 2     # 11.8 times the reference, and its deflection
    assert lines[1].startswith(f"{LABEL}: driving_tyre.vertical_stiffness: static deflection")
    assert "is 0.25 % of the tyre's radius 0.503 m (less than 0.5 %" in lines[1]


def test_side_tyre_without_preload_is_a_choice_not_a_slip(caplog):
    assert warnings_of({"overrides.guide_tyre.preload": 0.0}, caplog) == []


def test_out_of_round_amplitude_in_metres_warns(caplog):
    [line] = warnings_of({"wheels.out_of_round[0].amplitude_mm": 0.006}, caplog)
    assert line == (f"{CASE}: wheels.out_of_round[0].amplitude_mm: 0.006 mm is below {SMALL_AMPLITUDE_MM:g} mm, finer "
                    "than a rubber tyre is made round; did you mean 6 mm (the value given in metres)?")
    assert warnings_of({"wheels.out_of_round[0].amplitude_mm": 0.0}, caplog) == []     # round wheels
    assert warnings_of({"wheels.out_of_round[0].amplitude_mm": 0.05}, caplog) == []


def test_variants_built_from_a_case_do_not_repeat_its_warnings(caplog):
    case = load_case(CASE, {"overrides.car_body.mass": 25.0})
    caplog.clear()
    with caplog.at_level(logging.WARNING, logger="monorail_exu"):
        case.with_overrides({"run.duration_s": 20.0})
    assert not caplog.records


def test_command_line_shows_one_warning_line_per_slip(tmp_path, capsys):
    sheet = known_vehicles()["chongqing-l2"].read_text()
    assert sheet.count("vertical_stiffness: 400000.0") == 1
    path = tmp_path / "vehicle.yaml"
    path.write_text(sheet.replace("vertical_stiffness: 400000.0", "vertical_stiffness: 450.0"))
    assert main(["validate", str(path)]) == 0
    err = capsys.readouterr().err.splitlines()
    assert err[0] == (f"warning: {path}: air_spring.vertical_stiffness: 450 is 1/889 of the reference data sheet's "
                      "400000 (chongqing-l2), more than 10x off: a unit slip?")
    assert len(err) == 2 and err[1].startswith(f"warning: {path}: air_spring.vertical_stiffness: static deflection")
    case = tmp_path / "case.yaml"
    case.write_text("format: monorail-case/1\nvehicle: vehicle.yaml\nrun: {speeds_kmh: [60]}\n")
    assert main(["modes", str(case), "--json"]) == 0
    out = capsys.readouterr()
    assert len(out.err.splitlines()) == 2 and out.err.startswith(f"warning: {path}: air_spring.vertical_stiffness: ")


def test_a_study_s_variants_are_checked_for_slips_too(tmp_path, caplog):
    """A unit slip in a study's variants (an air-spring stiffness of 450, a car-body mass scaled
    to 5 %, an amplitude in metres) warns once per variant, naming the study file and the variant;
    the variants of the committed Fig. 14 study (20-200 %) warn nothing."""
    import logging

    from monorail_exu.studies.spec import load_study
    from tests.conftest import CASES

    path = tmp_path / "slips.yaml"
    path.write_text(f"""format: monorail-study/1
name: slips
base: {CASES / "chongqing_oor.yaml"}
speeds_kmh: [60]
one_at_a_time:
  overrides.air_spring.vertical_stiffness: [450.0, 450000.0]
  scale.car_body.mass: [0.05, 1.0]
  wheels.out_of_round[0].amplitude_mm: [0.006, 6.0]
""")
    with caplog.at_level(logging.WARNING, logger="monorail_exu"):
        load_study(path)
    said = [r.getMessage() for r in caplog.records if r.name == "monorail_exu.studies.spec"]
    assert any(m.startswith(f"{path}: variant 'overrides.air_spring.vertical_stiffness=450': "
                            "air_spring.vertical_stiffness: 450 is 1/889 of the reference") for m in said), said
    assert any(m.startswith(f"{path}: variant 'scale.car_body.mass=0.05': car_body.mass: 1150 is 1/20") for m in said)
    assert any(m.startswith(f"{path}: variant 'wheels.out_of_round[0].amplitude_mm=0.006': "
                            "wheels.out_of_round[0].amplitude_mm: 0.006 mm") for m in said)
    assert not any("=450000'" in m or "=1'" in m or "=6'" in m for m in said)
    caplog.clear()
    with caplog.at_level(logging.WARNING, logger="monorail_exu"):
        load_study(CASES / "studies" / "fig14_scaling.yaml")
    assert [r.getMessage() for r in caplog.records if r.name == "monorail_exu.studies.spec"] == []
