"""The driving tyres' effective rolling radius gain: how much of the dynamic deflection
modulates the longitudinal slip under in-phase wheel runout."""
import pytest

from monorail_exu.analysis.lines import line_amplitude
from monorail_exu.config.case import load_case
from monorail_exu.linear.path import _metrics
from monorail_exu.linear.system import LinearSystem
from monorail_exu.simulation.run import simulate_run
from tests.conftest import CASES, short

C_HAND = 2 * 3.141592653589793 * (0.503 - 0.0296)   # the static circumference, 2.974 m


def runout_case(gain):
    changes = short({"track.scale": 0.0, "overrides.driving_tyre.effective_radius_gain": gain}, duration=10.0)
    return load_case(CASES / "chongqing_oor.yaml", changes)


@pytest.fixture(scope="module")
def runs():
    return {g: simulate_run(runout_case(g), 60.0) for g in (0.0, 1.0)}


def test_without_radius_coupling_the_car_body_does_not_surge_at_the_line(runs):
    """In-phase runout on a smooth beam: with gain 1 (today) the car body's x line is
    0.2-0.35 m/s^2 (the issue's 0.2-0.3); with gain 0 the deflection no longer changes the
    rolling radius and the symmetric vehicle gets no longitudinal excitation at all."""
    f0 = 60 / 3.6 / C_HAND
    a = {g: line_amplitude(r.response["carbody_front_x"], 200.0, f0) for g, r in runs.items()}
    assert 0.2 < a[1.0] < 0.35
    assert a[0.0] < 1e-3 * a[1.0]
    for r in runs.values():
        assert r.rolling_circumference_m == pytest.approx(C_HAND, rel=1e-4)
    assert runs[0.0].rolling_circumference_m == runs[1.0].rolling_circumference_m


def test_linear_line_is_proportional_to_the_gain():
    channels = ["carbody_front_x", "bogie_front_x"]
    amp = {}
    for g in (1.0, 0.3):
        case = runout_case(g)
        m = _metrics(case, LinearSystem(case, 50.0, channels))
        amp[g] = [m[f"{ch}.oor_amplitude"] for ch in channels]
    for a1, a3 in zip(amp[1.0], amp[0.3]):
        assert a3 == pytest.approx(0.3 * a1, rel=0.01)
