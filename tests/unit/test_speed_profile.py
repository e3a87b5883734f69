"""A run at varying speed: the case key ``run.speed_profile`` and the motion it gives
(:mod:`monorail_exu.inputs.motion`), against closed forms of uniform acceleration."""
import numpy as np
import pytest

from monorail_exu.config.case import Case
from monorail_exu.errors import CaseError
from monorail_exu.inputs.motion import Motion


def case(run: dict) -> Case:
    return Case.from_dict({"format": "monorail-case/1", "run": run}, "c.yaml")


def test_constant_motion_is_v_t():
    t = np.arange(11) * 0.002
    m = Motion.constant(60 / 3.6, t)
    assert not m.varying and m.reference_speed == 60 / 3.6
    assert np.array_equal(m.distance, (60 / 3.6) * t) and np.all(m.acceleration == 0)


def test_profile_motion_is_uniform_acceleration_after_the_run_in():
    """Run-in 2 s at 30 km/h, then 30 -> 60 km/h in 10 s, then held: s, v, a against v0 t + a t^2 / 2."""
    t = np.arange(0, 15.0, 0.002)
    m = Motion.from_profile([[0, 30], [10, 60]], t, start_s=2.0)
    v0, a = 30 / 3.6, (30 / 3.6) / 10
    tau = np.clip(t - 2.0, 0, 10)
    expected_s = v0 * t + 0.5 * a * tau**2 + a * 10 * np.maximum(t - 12.0, 0)
    np.testing.assert_allclose(m.distance, expected_s, rtol=0, atol=1e-9)
    np.testing.assert_allclose(m.speed, v0 + a * tau, rtol=0, atol=1e-12)
    assert np.allclose(m.acceleration[(t >= 2) & (t < 12 - 1e-9)], a)
    assert np.all(m.acceleration[(t < 2) | (t >= 12)] == 0)
    assert m.reference_speed == pytest.approx(2 * v0)   # the highest
    assert m.distance_at(12.0) - m.distance_at(2.0) == pytest.approx(45 / 3.6 * 10, rel=1e-9)


def test_profile_key_sets_the_record_length():
    c = case({"speed_profile": [[0, 60], [5, 50], [20, 70]], "run_in_s": 3})
    assert c.run.varying_speed and c.run.duration_s == 20.0 and c.run.speeds_kmh is None
    assert "speeds_kmh" not in c.resolved()["run"]
    assert "speed_profile" not in case({"speeds_kmh": [60]}).resolved()["run"]


@pytest.mark.parametrize("run, message", [
    ({"speeds_kmh": [60], "speed_profile": [[0, 60], [20, 60]]}, "run: give exactly one of speeds_kmh"),
    ({}, "run: give exactly one of speeds_kmh"),
    ({"speed_profile": [[0, 60]]}, "run.speed_profile: needs at least two points"),
    ({"speed_profile": [[1, 60], [20, 60]]}, "run.speed_profile: the first point's time must be 0 s"),
    ({"speed_profile": [[0, 60], [20, 60], [20, 50]]}, "run.speed_profile: times must increase: point 2"),
    ({"speed_profile": [[0, 60], [20, 0]]}, "run.speed_profile: point 1: speed 0 km/h is not > 0"),
    ({"speed_profile": [[0, 60], [20, 90]]}, "run.speed_profile[1]: 90 km/h at 20 s is outside the vehicle's range"),
    ({"speed_profile": [[0, 60], [5, 60]]}, "shorter than 10 s"),
    ({"speed_profile": [[0, 60], [20, 60]], "duration_s": 30}, "duration_s: 30 s, but the record spans"),
])
def test_profile_refusals(run, message):
    with pytest.raises(CaseError) as err:
        case(run)
    text = str(err.value)
    assert text.startswith("c.yaml: ") and message in text and "\n" not in text, text


def test_inputs_are_read_at_the_travelled_distance():
    """A ramp: tyre i passes a local dip when x_start + s(t) + a_i is its centre (s in closed form),
    the rate is v(t) times the slope (against a central difference), and method 1's out-of-round
    is e cos(n s(t) / R + phi)."""
    from monorail_exu.config.vehicle import load_vehicle
    from monorail_exu.inputs.beam import local_dip
    from monorail_exu.inputs.excitation import tabulate_inputs
    from monorail_exu.inputs.wheels import Harmonic
    from monorail_exu.model.layout import tyre_layout

    tyres = tyre_layout(load_vehicle())
    step = 0.001
    t = np.arange(0, 12.0 + step / 2, step)
    motion = Motion.from_profile([[0, 30], [10, 60]], t, start_s=1.0)
    x0, centre = 5.0, 60.0
    beam = lambda x: local_dip(x, centre, 0.004, 1.0)   # noqa: E731
    harmonic = Harmonic(0, 2, 0.003, 0.4)
    inputs = tabulate_inputs(tyres, 99.0, t, step, x_start=x0, beam=beam, harmonics=[harmonic], motion=motion)
    v0, acc = 30 / 3.6, 30 / 3.6 / 10
    driving = [i for i, s in enumerate(tyres) if s.spin_index >= 0]
    r0 = tyres[driving[0]].rolling_radius
    oor = 0.003 * np.cos(2 * motion.distance / r0 + 0.4)
    for i in driving:
        d = centre - x0 - tyres[i].contact[0] - v0 * 1.0         # distance left after the run-in
        t_pass = 1.0 + (-v0 + np.sqrt(v0 * v0 + 2 * acc * d)) / acc
        u = inputs.u[:, i] - (oor if i == driving[0] else 0.0)
        assert abs(t[np.argmin(u)] - t_pass) <= step
    fd = np.gradient(inputs.u[:, 1], step)     # tyre 1: the dip only (its out-of-round is zero)
    inside = np.abs(inputs.ud[:, 1]) > 0.05 * np.max(np.abs(inputs.ud[:, 1]))   # away from the dip's ends
    assert inside.sum() > 50
    np.testing.assert_allclose(inputs.ud[inside, 1], fd[inside], rtol=5e-3)   # the difference is O((omega h)^2)
