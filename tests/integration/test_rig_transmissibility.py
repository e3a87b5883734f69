"""One-bogie test rig: transmissibility of the time-domain Exudyn model against the
analytic two-degree-of-freedom transfer function."""
import numpy as np
import pytest

from monorail_exu.analysis.lines import line_amplitude
from monorail_exu.config.case import load_case
from monorail_exu.simulation.run import simulate_run
from tests.conftest import CASES


def analytic_accelerations(case, f_hz, amplitude):
    """|car body| and |bogie| acceleration amplitudes for a vertical input under all
    driving tyres: car body on air springs on bogie on tyres, plus the vertical slip
    damping C_alpha / v of the 6 guide and stabilizing tyres."""
    v = case.vehicle
    speed = case.run.speeds_kmh[0] / 3.6
    m_c, m_b = v.car_body.mass, v.bogie.mass
    k_s, c_s = 2 * v.air_spring.vertical_stiffness, 2 * v.air_spring.vertical_damping
    k_t, c_t = 4 * v.driving_tyre.vertical_stiffness, 4 * v.driving_tyre.vertical_damping
    c_g = (4 * v.guide_tyre.cornering_stiffness + 2 * v.stabilizing_tyre.cornering_stiffness) / speed
    w = 2 * np.pi * f_hz
    s = 1j * w
    A = np.array([[m_c * s * s + c_s * s + k_s, -(c_s * s + k_s)],
                  [-(c_s * s + k_s), m_b * s * s + (c_s + c_t + c_g) * s + k_s + k_t]])
    z = np.linalg.solve(A, [0.0, (k_t + c_t * s) * amplitude])
    return np.abs(z) * w * w


@pytest.fixture(scope="module")
def rig():
    case = load_case(CASES / "rig_one_bogie.yaml")
    return case, simulate_run(case, case.run.speeds_kmh[0])


@pytest.mark.parametrize("f_hz", [1.0, 2.0, 5.6, 10.0, 20.0])
def test_transmissibility_within_one_percent(rig, f_hz):
    case, result = rig
    r = result.response
    amp = case.track.shaker.amplitude_mm * 1e-3
    car, bogie = analytic_accelerations(case, f_hz, amp)
    assert line_amplitude(r["carbody_front_z"], r.sample_rate_hz, f_hz) == pytest.approx(car, rel=0.01)
    assert line_amplitude(r["bogie_front_z"], r.sample_rate_hz, f_hz) == pytest.approx(bogie, rel=0.01)
