"""The case file's ``train`` section and ``wheels.out_of_round[].car``: defaults resolved against the vehicle
file, and the one-line refusals (file and key) of what a train cannot be."""
from __future__ import annotations

import numpy as np
import pytest

from monorail_exu.cli.main import main
from monorail_exu.config.case import Case
from monorail_exu.errors import CaseError
from monorail_exu.model.from_case import case_harmonics, vehicle_tyres
from monorail_exu.model.train import coupler_point
from monorail_exu.simulation.train_results import coupler_metrics


def case(**sections) -> Case:
    data = {"format": "monorail-case/1", "run": {"speeds_kmh": [60.0]}}
    data.update(sections)
    return Case.from_dict(data, source="t.yaml")


def refusal(**sections) -> str:
    with pytest.raises(CaseError) as err:
        case(**sections)
    return str(err.value)


def test_without_a_train_the_case_has_one_car():
    c = case()
    assert c.train is None and c.n_cars == 1


def test_the_defaults_come_from_the_vehicle_file():
    t = case(train={"cars": 6}).train
    # car_body.length 15.5 m + coupler.gap 0.4 m (chongqing-l2.yaml)
    assert t.spacing == pytest.approx(15.9)
    assert list(t.offsets) == pytest.approx([0.0, -15.9, -31.8, -47.7, -63.6, -79.5])
    assert t.couplers == [(1, 2), (2, 3), (3, 4), (4, 5), (5, 6)]
    assert t.coupler.longitudinal_stiffness == 1.0e7 and t.coupler.height == 0.9


def test_coupler_keys_of_the_case_replace_the_vehicle_s_alone():
    t = case(train={"cars": 2, "car_spacing_m": 16.5, "coupler": {"longitudinal_stiffness": 5e6}}).train
    assert t.spacing == 16.5
    assert t.coupler.longitudinal_stiffness == 5e6 and t.coupler.longitudinal_damping == 8.0e4


def test_the_coupler_acts_in_the_middle_of_the_gap():
    c = case(train={"cars": 3})
    # car 2's rear end at -15.9 - 7.75, car 3's front end at -31.8 + 7.75: the middle is -23.85
    assert coupler_point(c.vehicle, c.train, 2) == pytest.approx([-23.85, 0.0, 0.9])


@pytest.mark.parametrize("sections, message", [
    ({"train": {"cars": 2, "car_spacing_m": 15.0}},
     "t.yaml: train.car_spacing_m: 15 m is not more than the car body's length 15.5 m (car_body.length): the cars "
     "would overlap"),
    ({"train": {"cars": 3}, "wheels": {"out_of_round": [{"amplitude_mm": 1.0, "car": 4}]}},
     "t.yaml: wheels.out_of_round[0].car: car 4 is beyond the train's cars 1-3 (train.cars)"),
    ({"wheels": {"out_of_round": [{"amplitude_mm": 1.0, "car": 2}]}},
     "t.yaml: wheels.out_of_round[0].car: car 2 is beyond the case's one car (no train section)"),
    ({"train": {"cars": 3, "powered": [1, 4, 1]}},
     "t.yaml: train.powered[1]: car 4 is beyond the train's cars 1-3 (train.cars)\n"
     "t.yaml: train.powered[2]: car 1 is named twice"),
    ({"train": {"cars": 2}, "track": {"route": [{"type": "curve", "length_m": 50.0, "radius_m": 300.0}]}},
     "t.yaml: track.route: a train (train.cars: 2) does not run with a curved route yet"),
])
def test_refusals_are_one_line_each_naming_file_and_key(sections, message):
    assert refusal(**sections) == message


def test_schema_refusals_name_the_key():
    assert "train.cars" in refusal(train={"cars": 0})
    assert "train.cars" in refusal(train={"cars": 17})
    assert "train.coupler.lateral_stifness" in refusal(train={"cars": 2, "coupler": {"lateral_stifness": 1.0}})


def test_the_cli_refuses_a_bad_train_with_exit_2(tmp_path, capsys):
    path = tmp_path / "bad.yaml"
    path.write_text("format: monorail-case/1\nrun: {speeds_kmh: [60]}\ntrain: {cars: 2, car_spacing_m: 10}\n")
    assert main(["validate", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "train.car_spacing_m: 10 m is not more than" in err[0]


def test_train_tyres_are_each_car_s_own_moved_back():
    c = case(train={"cars": 3})
    one = vehicle_tyres(case())
    tyres = vehicle_tyres(c)
    n = len(one)
    assert len(tyres) == 3 * n
    for k in range(3):
        for a, b in zip(one, tyres[k * n:(k + 1) * n]):
            assert b.name == f"car{k + 1}_{a.name}"
            assert b.contact[0] == pytest.approx(a.contact[0] - 15.9 * k, abs=1e-12)
            assert b.bogie == a.bogie + 2 * k
            assert b.spin_index == (a.spin_index + 4 * k if a.spin_index >= 0 else -1)


def test_out_of_round_on_one_car_is_on_its_driving_tyres_alone():
    c = case(train={"cars": 3}, wheels={"out_of_round": [{"amplitude_mm": 2.0, "car": 2},
                                                          {"amplitude_mm": 1.0, "order": 2}]})
    h = case_harmonics(c, vehicle_tyres(c))
    car2 = [x for x in h if x.order == 1]
    assert sorted(x.tyre for x in car2) == list(range(8, 16))   # car 2's 8 driving tyres among 24
    assert all(x.amplitude == pytest.approx(2e-3) for x in car2)
    assert sorted(x.tyre for x in h if x.order == 2) == list(range(24))


def test_coupler_metrics_of_known_forces():
    t = np.arange(0.0, 10.0, 0.01)
    force = np.column_stack([-(500.0 + 100.0 * np.sin(2 * np.pi * t)), 30.0 * np.cos(t), -40.0 + 0 * t])
    m = coupler_metrics(t, {(1, 2): force}, t_start=2.0, duration=5.0)
    assert m[0]["between"] == [1, 2]
    assert m[0]["longitudinal_mean_n"] == pytest.approx(500.0, abs=1e-6)   # tension positive; 5 whole periods
    assert m[0]["longitudinal_max_n"] == pytest.approx(600.0, abs=0.1)
    assert m[0]["vertical_max_n"] == pytest.approx(40.0)
    assert m[0]["lateral_max_n"] == pytest.approx(30.0 * np.max(np.abs(np.cos(t[(t >= 2) & (t < 7)]))), abs=1e-3)


def test_the_slack_kernel_is_the_dead_band_with_its_moments():
    from monorail_exu.model.coupler_slack import dead_band_remainder, pack_slack_constants, slack_step

    k, c, s = 1e7, 8e4, 0.01
    assert dead_band_remainder(0.003, 0.2, k, c, s / 2) == pytest.approx(-k * 0.003 - c * 0.2)   # inside: nothing
    assert dead_band_remainder(0.008, 0.2, k, c, s / 2) == pytest.approx(-k * 0.005)   # beyond: k (e - s/2) + c e'
    assert dead_band_remainder(-0.008, 0.0, k, c, s / 2) == pytest.approx(k * 0.005)
    r0, r1 = np.array([-7.95, 0.0, -0.7]), np.array([7.95, 0.0, -0.7])   # arms from the two car bodies' centres
    fc, ic = pack_slack_constants([(r0, r1)], np.arange(12), k, c, s, 0.002, 10)
    q = np.zeros(12)
    q[6] = -0.008   # the rear car 8 mm back: e = -8 mm, beyond the band by 3 mm
    force, record = np.zeros(12), np.zeros((10, 1))
    slack_step(q, np.zeros(12), np.zeros(12), 0.002, np.zeros(2), fc, ic, force, record)
    rem = k * 0.005   # f - k e = k (e + s/2) - k e
    assert record[1, 0] == pytest.approx(rem)
    assert force[[0, 4, 5]] == pytest.approx([rem, r0[2] * rem, 0.0])
    assert force[[6, 10, 11]] == pytest.approx([-rem, -r1[2] * rem, 0.0])
    q[10] = 0.001   # the rear car pitched: its coupler point moves along x by theta_y r_z
    force[:] = 0.0
    slack_step(q, np.zeros(12), np.zeros(12), 0.004, np.zeros(2), fc, ic, force, record)
    assert record[2, 0] == pytest.approx(dead_band_remainder(-0.008 + 0.001 * r1[2], 0.0, k, c, s / 2))


def test_a_worn_tyre_on_one_car_of_a_train():
    c = case(train={"cars": 3}, wheels={"radius_offset_mm": {"car2_driving_rear_2_left": -3.0,
                                                             "driving_front_1_right": -1.0}})
    tyres = {t.name: t.radius for t in vehicle_tyres(c)}
    r0 = c.vehicle.driving_tyre.radius
    assert tyres["car2_driving_rear_2_left"] == pytest.approx(r0 - 3e-3)
    assert tyres["car1_driving_rear_2_left"] == tyres["car3_driving_rear_2_left"] == r0
    assert all(tyres[f"car{k}_driving_front_1_right"] == pytest.approx(r0 - 1e-3) for k in (1, 2, 3))


def test_a_worn_tyre_beyond_the_train_is_refused():
    assert refusal(train={"cars": 2}, wheels={"radius_offset_mm": {"car3_driving_rear_2_left": -3.0}}) == (
        "t.yaml: wheels.radius_offset_mm.car3_driving_rear_2_left: car 3 is beyond the train's cars 1-2 (train.cars)")
    wrong = refusal(train={"cars": 2}, wheels={"radius_offset_mm": {"car1_guide_front_1_left": 1.0}})
    assert "car1_guide_front_1_left: not a driving tyre" in wrong
