"""The dotted-key language: parse, format, get, set, check against a schema, messages."""
from __future__ import annotations

from pathlib import Path

import pytest

from monorail_exu.config.case import CaseModel, load_case, parse_set
from monorail_exu.config.keys import (
    check_data_key,
    check_model_key,
    format_key,
    get_key,
    lookup,
    model_has_key,
    parse_key,
    set_key,
)
from monorail_exu.errors import CaseError

CASES = Path(__file__).resolve().parents[2] / "cases"


@pytest.mark.parametrize("key, parts", [
    ("run", ["run"]),
    ("scale.car_body.mass", ["scale", "car_body", "mass"]),
    ("wheels.out_of_round[0].amplitude_mm", ["wheels", "out_of_round", 0, "amplitude_mm"]),
    ("a[2][10].b_c-d", ["a", 2, 10, "b_c-d"]),
    ("_x.y1", ["_x", "y1"]),
])
def test_parse_and_format_round_trip(key, parts):
    assert parse_key(key) == parts
    assert format_key(parts) == key


@pytest.mark.parametrize("key, problem", [
    ("a..b", "an empty name at column 3"),
    ("a.", "an empty name at column 3"),
    (".a", "no name at column 1"),
    ("a[x]", "index [x] is not a whole number (column 2)"),
    ("a[-1]", "index [-1] is not a whole number (column 2)"),
    ("a[0", "'[' at column 2 is not closed"),
    ("a[0]b", "unexpected 'b' at column 5"),
    ("a b", "unexpected ' ' at column 2"),
    ("1a", "a name cannot start with '1' (column 1)"),
    ("", "empty key"),
])
def test_malformed_keys_are_refused_with_the_problem(key, problem):
    with pytest.raises(CaseError) as err:
        parse_key(key, f"study.yaml: grid.{key}")
    assert str(err.value) == (f"study.yaml: grid.{key}: not a dotted key: {problem} "
                              "(expected e.g. scale.car_body.mass or wheels.out_of_round[0].amplitude_mm)")


def test_message_defaults_to_the_key():
    with pytest.raises(CaseError, match=r"^a\.\.b: not a dotted key"):
        parse_key("a..b")


DATA = {"run": {"speeds_kmh": [40, 60]}, "wheels": {"out_of_round": [{"amplitude_mm": 6.0}]}, "seed": 1}


def test_get_with_list_indices():
    assert get_key(DATA, "wheels.out_of_round[0].amplitude_mm") == 6.0
    assert get_key(DATA, "run.speeds_kmh[1]") == 60
    assert get_key(DATA, "run.speeds_kmh[2]") is None
    assert get_key(DATA, "run.speed_kmh", default="unset") == "unset"
    assert get_key(DATA, "seed.x") is None
    assert lookup(DATA, ["run", "speeds_kmh", 0]) == 40


@pytest.mark.parametrize("key, message", [
    ("run.speed_kmh", "k: unknown key 'speed_kmh' (did you mean 'run.speeds_kmh'?)"),
    ("run.speeds_kmh[2]", "k: index [2] does not exist ('run.speeds_kmh' has 2 entries)"),
    ("wheels.out_of_round[1].amplitude_mm", "k: index [1] does not exist ('wheels.out_of_round' has 1 entry)"),
    ("seed.x", "k: 'seed' is a value, not a section"),
    ("seed[0]", "k: 'seed' is not a list (no index [0])"),
])
def test_lookup_errors_name_the_key(key, message):
    with pytest.raises(CaseError) as err:
        lookup(DATA, key, "k")
    assert str(err.value) == message


def test_set_in_place_with_indices_and_creation():
    data = {"wheels": {"out_of_round": [{"amplitude_mm": 6.0}]}}
    set_key(data, "wheels.out_of_round[0].amplitude_mm", 3)
    assert data["wheels"]["out_of_round"][0]["amplitude_mm"] == 3
    set_key(data, "run.duration_s", 20, create=True)
    assert data["run"] == {"duration_s": 20}
    with pytest.raises(CaseError, match=r"^k: unknown key 'run'"):
        set_key({"wheels": {}}, "run.duration_s", 20, "k")
    with pytest.raises(CaseError) as err:
        set_key({}, "track.local_defects[0].depth_mm", 1, "k", create=True)
    assert str(err.value) == "k: index [0] does not exist ('track.local_defects' is not set)"
    with pytest.raises(CaseError) as err:
        set_key(data, "wheels.out_of_round[3]", {}, "k", create=True)
    assert str(err.value) == "k: index [3] does not exist ('wheels.out_of_round' has 1 entry)"
    with pytest.raises(CaseError, match=r"^k: unknown key 'amplitud' \(did you mean 'x.amplitude_mm'\?\)"):
        set_key(data["wheels"]["out_of_round"][0], "amplitud", 1, "k", hint_prefix="x.")


def test_check_against_the_case_schema():
    check_model_key(CaseModel, "wheels.out_of_round[0].amplitude_mm")
    check_model_key(CaseModel, "track.local_defects[3].depth_mm")
    check_model_key(CaseModel, "wheels.radius_offset_mm.driving_front_1_left")  # a free mapping
    check_model_key(CaseModel, "track.class")  # an alias
    assert model_has_key(CaseModel, "track.shaker.amplitude_mm")
    assert not model_has_key(CaseModel, "track.shaker.amplitude")
    cases = {
        "wheels.out_of_round[0].amplitude_mmm":
            "unknown key 'amplitude_mmm' (did you mean 'wheels.out_of_round[0].amplitude_mm'?)",
        "wheels.out_of_rond[0].amplitude_mm":
            "unknown key 'out_of_rond' (did you mean 'wheels.out_of_round[0].amplitude_mm'?)",
        "track.seed[0]": "'track.seed' is not a list (no index [0])",
        "run.duration_s.x": "'run.duration_s' is a value, not a section",
        "qqq": "unknown key 'qqq' (expected one of: ",
    }
    for key, problem in cases.items():
        with pytest.raises(CaseError) as err:
            check_model_key(CaseModel, key, f"f.yaml: {key}")
        assert str(err.value).startswith(f"f.yaml: {key}: {problem}")
    with pytest.raises(CaseError) as err:
        check_model_key(CaseModel, "run.speed_kmh", "w", full_hint=False)
    assert str(err.value) == "w: unknown key 'speed_kmh' (did you mean 'speeds_kmh'?)"


def test_check_against_data_suggests_the_whole_key():
    vehicle = {"car_body": {"mass": 1.0, "inertia": [1, 2, 3]}, "bogie": {"mass": 2.0}}
    assert check_data_key(vehicle, "car_body.inertia[2]") == 3
    with pytest.raises(CaseError) as err:
        check_data_key(vehicle, "carbody.mass", "s: scale.carbody.mass", hint_prefix="scale.")
    assert str(err.value) == "s: scale.carbody.mass: unknown key 'carbody' (did you mean 'scale.car_body.mass'?)"
    with pytest.raises(CaseError) as err:
        check_data_key(vehicle, "bogie.mas", "p", what="vehicle key")
    assert str(err.value) == "p: unknown vehicle key 'mas' (did you mean 'bogie.mass'?)"


def test_set_with_a_list_index_on_a_case():
    """``--set wheels.out_of_round[0].amplitude_mm=3`` changes the first defect only."""
    changes = parse_set(["wheels.out_of_round[0].amplitude_mm=3"])
    assert changes == {"wheels.out_of_round[0].amplitude_mm": 3}
    case = load_case(CASES / "chongqing_oor.yaml", changes)
    assert case.wheels.out_of_round[0].amplitude_mm == 3.0
    assert case.wheels.out_of_round[0].order == 1
    src = CASES / "chongqing_oor.yaml"
    with pytest.raises(CaseError) as err:
        load_case(src, {"wheels.out_of_round[1].amplitude_mm": 3})
    assert str(err.value) == (f"{src}: wheels.out_of_round[1].amplitude_mm: index [1] does not exist "
                              "('wheels.out_of_round' has 1 entry)")
    with pytest.raises(CaseError) as err:
        load_case(src, {"wheels.out_of_round[0].amplitude": 3})
    assert str(err.value) == (f"{src}: wheels.out_of_round[0].amplitude: unknown key 'amplitude' "
                              "(did you mean 'amplitude_mm'?)")
    with pytest.raises(CaseError, match=r"^--set a\[0=1: not a dotted key: '\[' at column 2 is not closed"):
        parse_set(["a[0=1"])


def test_vehicle_keys_take_indices_too():
    case = load_case(CASES / "chongqing_oor.yaml", {"scale.car_body.inertia[0]": 2.0})
    base = load_case(CASES / "chongqing_oor.yaml")
    assert case.vehicle.car_body.inertia[0] == pytest.approx(2 * base.vehicle.car_body.inertia[0])
    assert case.vehicle.car_body.inertia[1:] == base.vehicle.car_body.inertia[1:]
    with pytest.raises(CaseError, match=r"scale\.car_body\.inertia\[3\]: index \[3\] does not exist "
                                        r"\('car_body\.inertia' has 3 entries\)"):
        load_case(CASES / "chongqing_oor.yaml", {"scale.car_body.inertia[3]": 2.0})
