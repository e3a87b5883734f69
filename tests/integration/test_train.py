"""A train of cars against independent answers: one car alone, cars that do not touch, a worn car.

Every car of a train is the full vehicle at its own track position; with couplers of zero stiffness
and damping nothing joins the cars, so each must ride as the single car does on the same track,
its own delay (k - 1) d / v later. The track here is deterministic (a periodic span sag and a local
dip, no random profile): a random profile is drawn over the stretch the run covers, which a longer
train changes. Records of 10 s (the shortest run), 2 s of run-in.
"""
from __future__ import annotations

import copy

import numpy as np
import pytest

from monorail_exu.analysis.lines import line_amplitude
from monorail_exu.config.case import Case
from monorail_exu.simulation.metrics import flat_metrics, run_metrics
from monorail_exu.simulation.run import simulate_run

SPACING = 15.9   # m, car_body.length 15.5 + coupler.gap 0.4 of chongqing-l2
ZERO_COUPLER = {k: 0.0 for k in ("longitudinal_stiffness", "longitudinal_damping", "lateral_stiffness",
                                 "lateral_damping", "vertical_stiffness", "vertical_damping")}
#: Below this rms (m/s^2) a channel carries round-off only (no lateral input on the deterministic track).
ROUND_OFF = 1e-12


def case(train=None, start=100.0, **sections) -> Case:
    data = {"format": "monorail-case/1", "run": {"speeds_kmh": [60.0], "duration_s": 10.0, "run_in_s": 2.0},
            "output": {"plots": False},
            "track": {"scale": 0.0, "start_position_m": start, "beam_span": {"span_m": 22.0, "amplitude_mm": 3.0},
                      "local_defects": [{"position_m": 140.0, "depth_mm": 3.0}]}}
    if train is not None:
        data["train"] = train
    data.update(copy.deepcopy(sections))
    return Case.from_dict(data)


def rms(x) -> float:
    x = np.asarray(x)
    return float(np.sqrt(np.mean((x - x.mean()) ** 2)))


def rms_errors(train_channels: dict, single_channels: dict, prefix: str) -> dict:
    """Per channel of the single car: |rms(train car) - rms(single)| / rms(single), or the absolute
    difference (m/s^2) of a round-off channel."""
    out = {}
    for name, x in single_channels.items():
        a, b = rms(train_channels[prefix + name]), rms(x)
        out[name] = abs(a - b) / b if b > ROUND_OFF else abs(a - b)
    return out


@pytest.fixture(scope="module")
def single():
    return simulate_run(case(), 60.0)


def test_a_one_car_train_is_the_single_car(single):
    one = simulate_run(case({"cars": 1}), 60.0)
    channels = one.response.channels
    assert sorted(channels) == sorted(f"car1_{n}" for n in single.response.channels)
    errors = rms_errors(channels, single.response.channels, "car1_")
    assert max(errors.values()) <= 1e-9, errors
    assert one.couplers == [] and one.train_cars == 1


def test_cars_without_couplers_each_ride_as_the_single_car_on_its_own_stretch(single):
    train = simulate_run(case({"cars": 3, "coupler": ZERO_COUPLER}), 60.0).response.channels
    worst = {}
    for k in range(1, 4):
        alone = single if k == 1 else simulate_run(case(start=100.0 - SPACING * (k - 1)), 60.0)
        errors = rms_errors(train, alone.response.channels, f"car{k}_")
        worst[k] = max(errors.values())
        assert worst[k] <= 1e-6, (k, errors)
    # measured: 2.1e-7, 1.0e-7, 1.0e-7 (Newton's relative tolerance 1e-6 of the larger system)


def test_couplers_carry_force_and_change_the_ride(single):
    result = simulate_run(case({"cars": 3}), 60.0)
    assert [c["between"] for c in result.couplers] == [[1, 2], [2, 3]]
    for c in result.couplers:   # the dip and the sag pitch the cars against each other
        assert c["vertical_max_n"] > 10.0 and c["longitudinal_max_n"] > 10.0
    errors = rms_errors(result.response.channels, single.response.channels, "car1_")
    assert errors["carbody_front_z"] > 1e-3   # coupled, car 1 no longer rides as a car alone
    row = flat_metrics(result.response, result.rolling_circumference_m)   # a study's columns: every car's
    for k in (1, 2, 3):
        assert row[f"car{k}_carbody_front_z.rms"] == pytest.approx(rms(result.response[f"car{k}_carbody_front_z"]))
        assert f"car{k}_carbody_rear_y.sperling" in row


def test_out_of_round_on_car_2_alone_is_car_2_s_line():
    c = case({"cars": 3}, wheels={"out_of_round": [{"amplitude_mm": 6.0, "car": 2}]},
             track={"scale": 1.0, "start_position_m": 100.0})
    result = simulate_run(c, 60.0)
    r = result.response
    f = 60.0 / 3.6 / result.rolling_circumference_m
    ratios = {}
    for name in ("carbody_front_z", "carbody_centre_z", "carbody_rear_z", "bogie_front_z", "bogie_rear_z"):
        lines = {k: line_amplitude(r[f"car{k}_{name}"], r.sample_rate_hz, f) for k in (1, 2, 3)}
        ratios[name] = min(lines[2] / lines[1], lines[2] / lines[3])
        assert ratios[name] >= 5.0, (name, lines)
    metrics = run_metrics(r)
    assert "car2_carbody_front" in metrics["en12299_nmv"]
    # running safety per car, each car's tyres by kind: car 2's driving tyres swing most
    assert sorted(result.safety) == ["car1", "car2", "car3"]
    load = {k: result.safety[f"car{k}"]["driving_tyre_load_ratio_max"] for k in (1, 2, 3)}
    assert load[2] > 3 * max(load[1], load[3]), load
    assert "driving_front_1_left" in result.safety["car2"]["driving_tyre_load_ratio"]


def test_coupler_force_under_traction_is_the_mass_behind_times_the_acceleration():
    """A 6-car train accelerating from 40 to 58 km/h in 10 s (jerk-limited) with car 1 alone motored, on
    a smooth beam without running resistance: in the steady part the mean force in the coupler behind
    car k is the mass of the 6 - k cars behind it times the acceleration, each car's mass M plus the
    surge mass J_a / R_a^2 of its four axles, whose wheels the pull also spins up."""
    from monorail_exu.model.from_case import case_motion

    c = Case.from_dict({"format": "monorail-case/1", "run": {"speed_profile": [[0, 40], [10, 58]], "run_in_s": 2.0},
                        "output": {"plots": False}, "track": {"scale": 0.0},
                        "overrides": {"running_resistance.rolling_coefficient": 0.0,
                                      "running_resistance.drag_area": 0.0},
                        "train": {"cars": 6, "powered": [1]}})
    result = simulate_run(c, None)
    t = result.forces["time"]
    grid = np.arange(int(round(12.5 / c.solver.step_s)) + 1) * c.solver.step_s
    motion = case_motion(c, grid, None)
    steady = (t >= 2.0) & (t < 8.0)   # of the record; the jerk-limited ramps end 0.5 s in and begin 0.5 s before 10 s
    a = float(np.mean(np.interp(c.run.run_in_s + t[steady], motion.time, motion.acceleration)))
    assert a == pytest.approx(0.528, abs=1e-3)   # 5 m/s over 10 s less the ramps: a (10 s - a / j) = 5 m/s
    v = c.vehicle
    axle_radius = result.rolling_circumference_m / (2 * np.pi)
    car_mass = v.total_mass + 4 * (2 * v.driving_tyre.spin_inertia) / axle_radius**2   # 34 000 + 892 kg
    errors = []
    for k in range(1, 6):
        force = float(np.mean(result.forces[f"coupler_{k}_{k + 1}_fx"][steady]))
        errors.append(force / ((6 - k) * car_mass * a) - 1.0)
    assert max(abs(e) for e in errors) <= 0.01, errors
    # measured: +0.14, +0.31, +0.48, +0.60, +0.65 % behind cars 1-5


def test_a_coupler_with_slack_still_carries_the_mass_behind_once_the_slack_is_taken_up():
    """Two cars, car 1 motored, 10 mm of free play, 40 -> 76 km/h in 20 s: the coupler's mean force is the
    second car's mass times the acceleration (as without slack), and it is reported as the dead band's
    force k (e - s/2), not the linear connector's k e (which would be 50 kN more)."""
    from monorail_exu.model.from_case import case_motion

    c = Case.from_dict({"format": "monorail-case/1", "run": {"speed_profile": [[0, 40], [20, 76]], "run_in_s": 2.0},
                        "output": {"plots": False}, "track": {"scale": 0.0},
                        "overrides": {"running_resistance.rolling_coefficient": 0.0,
                                      "running_resistance.drag_area": 0.0},
                        "train": {"cars": 2, "powered": [1], "coupler": {"slack_mm": 10.0}}})
    result = simulate_run(c, None)
    t = result.forces["time"]
    grid = np.arange(int(round(22.5 / c.solver.step_s)) + 1) * c.solver.step_s
    motion = case_motion(c, grid, None)
    steady = (t >= 4.0) & (t < 18.0)
    a = float(np.mean(np.interp(c.run.run_in_s + t[steady], motion.time, motion.acceleration)))
    v = c.vehicle
    axle_radius = result.rolling_circumference_m / (2 * np.pi)
    car_mass = v.total_mass + 4 * (2 * v.driving_tyre.spin_inertia) / axle_radius**2
    force = result.forces["coupler_1_2_fx"][steady]
    assert float(np.mean(force)) == pytest.approx(car_mass * a, rel=1e-3)   # measured: -0.026 %
    assert float(np.std(force)) < 100.0   # steady: the slack stays taken up


def test_within_the_slack_the_linear_connector_s_force_is_taken_back():
    """The dead band acts in the run: accelerating, the pulled car's coupler end sits beyond the band, so each
    step's remainder is the band's k s/2 (50 kN at 1e7 N/m and 10 mm), and the reported force is the
    connector's k e + c e' plus that remainder."""
    from monorail_exu.model.from_case import model_for_case
    from monorail_exu.model.solver import SolverSettings, solve

    c = Case.from_dict({"format": "monorail-case/1", "run": {"speed_profile": [[0, 40], [10, 58]], "run_in_s": 2.0},
                        "output": {"plots": False}, "track": {"scale": 0.0},
                        "train": {"cars": 2, "powered": [1], "coupler": {"slack_mm": 10.0}}})
    model = model_for_case(c, None, duration_s=12.0)
    solution = solve(model, SolverSettings(), 12.0)
    steady = (solution.time >= 6.0) & (solution.time < 11.0)
    rows = np.rint(solution.time[steady] / model.step).astype(int)
    assert model.slack_record[rows, 0] == pytest.approx(1e7 * 0.005, rel=1e-12)
    linear = -np.asarray(model.mbs.GetSensorStoredData(model.coupler_sensors[(1, 2)]))[steady, 1]
    reported = -solution.coupler_force[(1, 2)][steady, 0]
    assert reported == pytest.approx(linear - 1e7 * 0.005, rel=1e-12)
    assert 15e3 < float(np.mean(reported)) < 25e3   # about 35 t at 0.53 m/s^2 plus the running resistance


def test_surge_modes_of_a_train_with_soft_couplers_are_the_mass_chain_s():
    """Couplers of 1e5 N/m (undamped), far softer than the traction links (2e6 N/m) and below every
    suspension mode: the six cars surge as a chain of masses m (each car's 34 t plus its four axles'
    surge mass J_a / R_a^2) on springs k, whose modes are 2 sqrt(k / m) sin(j pi / 2N), j = 1..N-1."""
    from monorail_exu.linear.modes import case_modes

    k = 1e5
    c = Case.from_dict({"format": "monorail-case/1", "run": {"speeds_kmh": [60.0]},
                        "train": {"cars": 6, "coupler": {"longitudinal_stiffness": k, "longitudinal_damping": 0.0}}})
    v = c.vehicle
    axle_radius = v.driving_tyre.radius - v.static_tyre_deflection
    m = v.total_mass + 4 * (2 * v.driving_tyre.spin_inertia) / axle_radius**2
    chain = [2 * np.sqrt(k / m) * np.sin(j * np.pi / 12) / (2 * np.pi) for j in range(1, 6)]
    modes = case_modes(c, 60.0)
    surge = [mode for mode in modes if mode.label.split("_", 1)[1].startswith("carbody_surge")][:5]
    assert [mode.frequency_hz for mode in surge] == pytest.approx(chain, rel=0.01)
    # measured: +0.02, -0.12, -0.30, -0.47, -0.62 % (0.1395 ... 0.5173 Hz against 0.1395 ... 0.5205 Hz)
    assert all(mode.label.startswith("car") for mode in modes)   # every mode names its car
    assert {mode.label.split("_", 1)[0] for mode in modes} >= {f"car{k}" for k in range(1, 7)}


def test_the_linear_path_refuses_a_train():
    from monorail_exu.errors import CaseError
    from monorail_exu.linear.system import LinearSystem

    with pytest.raises(CaseError, match="train: the linear path's frequency responses"):
        LinearSystem(case({"cars": 2}), 60.0)


def test_modes_of_a_train_on_the_command_line(tmp_path, capsys):
    import json

    from monorail_exu.cli.main import main

    path = tmp_path / "t.yaml"
    path.write_text("format: monorail-case/1\nrun: {speeds_kmh: [60]}\ntrain: {cars: 2}\n")
    assert main(["modes", str(path), "--json"]) == 0
    labels = [m["label"] for m in json.loads(capsys.readouterr().out)["modes"]]
    assert {label.split("_", 1)[0] for label in labels} == {"car1", "car2"}
    assert any(label.endswith("carbody_bounce") for label in labels)
    assert main(["modes", str(path), "--plot", str(tmp_path / "p")]) == 2
    assert "--plot: the mode drawings are of one car" in capsys.readouterr().err
    assert not (tmp_path / "p").exists()
