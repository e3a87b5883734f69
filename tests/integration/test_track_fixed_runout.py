"""``phase: track_fixed`` (the study's method 1 read literally: one irregularity fixed to
the beam) in the time domain, against the linear path and against a hand answer.

6 mm eccentricity on a smooth beam (``track.scale: 0``): the out-of-round line alone.
Under this reading the bogies pitch, and at 6 mm the pitch drives the guide and
stabilizing tyres' vertical slip (C_alpha (theta - z'/v)) into the curved part of their
Fiala law, which the linearization about static equilibrium does not see (the car-body
floor line then differs from the linear path by up to 15 %, front floor at 50 km/h).
The linear-path comparison therefore raises those tyres' friction (friction x 100: the
slip law stays on its tangent) and agrees to 0.2 %; the hand-answer checks use the data
sheet.
"""
import numpy as np
import pytest

from monorail_exu.analysis.lines import line_amplitude
from monorail_exu.config.case import load_case
from monorail_exu.linear import path as F
from monorail_exu.simulation.run import simulate_run
from tests.conftest import CASES, short

SPEEDS = (40.0, 50.0, 60.0, 70.0)
FLOOR = ("carbody_front_z", "carbody_centre_z", "carbody_rear_z")
CHANNELS = FLOOR + ("bogie_front_z", "bogie_rear_z")
TANGENT_SLIP = {"overrides": {"guide_tyre.friction": [60.0, 80.0], "stabilizing_tyre.friction": [60.0, 80.0]}}
FS = 200.0


def runout_case(speed, phase="track_fixed", method="equivalent_irregularity", **extra):
    changes = short({"track.scale": 0.0, "wheels.method": method,
                     "wheels.out_of_round": [{"tyres": "all", "order": 1, "amplitude_mm": 6.0, "phase": phase}]},
                    speeds=(speed,))
    changes.update(extra)
    return load_case(CASES / "chongqing_oor.yaml", changes)


def lines(case, speed):
    """Time-domain line amplitude per channel (m/s^2) and the run."""
    run = simulate_run(case, speed)
    f0 = speed / 3.6 / run.rolling_circumference_m
    return {ch: line_amplitude(run.response[ch], FS, f0) for ch in CHANNELS}, run, f0


@pytest.mark.parametrize("method, speed, amplitude_mm, slip", [("equivalent_irregularity", v, 6.0, TANGENT_SLIP)
                                                                for v in SPEEDS]
                         + [("radius_deviation", v, 0.6, {}) for v in (40.0, 70.0)])
def test_linear_path_agrees_with_the_time_domain(method, speed, amplitude_mm, slip):
    """Method 1 at 6 mm on the tangent of the side tyres' slip law; method 2 at 0.6 mm on
    the data sheet (at 6 mm its wheel-angle terms add up to 12 % on the small centre line,
    a nonlinearity of the time-domain model that the linearization drops)."""
    defect = [{"tyres": "all", "order": 1, "amplitude_mm": amplitude_mm, "phase": "track_fixed"}]
    case = runout_case(speed, method=method, **{"wheels.out_of_round": defect}, **slip)
    linear = F.linear_run_metrics(case, speed)
    measured, _, _ = lines(case, speed)
    for ch in CHANNELS:
        assert measured[ch] == pytest.approx(linear[f"{ch}.oor_amplitude"], rel=0.05), ch


@pytest.fixture(scope="module")
def nominal():
    """Data-sheet vehicle at 40 and 70 km/h under both readings: line amplitudes and the
    line of the front bogie's axle loads, summed (bounce) and differenced (pitch), N."""
    out = {}
    for phase in ("in_phase", "track_fixed"):
        for speed in (40.0, 70.0):
            amp, run, f0 = lines(runout_case(speed, phase), speed)

            def axle(a, run=run):
                return sum(run.forces[f"driving_front_{a}_{s}_normal_force"] for s in ("left", "right"))

            amp["axle_sum"] = line_amplitude(axle(1) + axle(2), FS, f0) / 2
            amp["axle_difference"] = line_amplitude(axle(1) - axle(2), FS, f0) / 2
            out[phase, speed] = amp
    return out


@pytest.mark.parametrize("speed", (40.0, 70.0))
def test_track_fixed_pitches_the_bogies_instead_of_bouncing_them(nominal, speed):
    """Hand answer: the axles are 1.5 m apart, C = 2.974 m, so they meet the irregularity
    181.6 deg apart: the bogie's axle loads swing against each other (pitch), not together
    (bounce), and the car body, which sees the bogies' bounce, gets little of the line."""
    fixed, same = nominal["track_fixed", speed], nominal["in_phase", speed]
    assert fixed["axle_difference"] > 10 * fixed["axle_sum"]
    assert same["axle_sum"] > 5 * same["axle_difference"]
    assert fixed["carbody_centre_z"] < 0.1 * same["carbody_centre_z"]
    assert max(fixed[ch] for ch in FLOOR) < 0.7 * max(same[ch] for ch in FLOOR)


def test_track_fixed_floor_line_is_largest_at_low_speed(nominal):
    """The issue's independent linear model: floor line about 0.69 m/s^2 at 40 km/h and
    0.14 at 70, falling with speed (a vertical-plane model, not this 3-D vehicle: 10 %
    at 40 km/h, 20 % at 70 km/h, where the line is small)."""
    floor = {v: max(nominal["track_fixed", v][ch] for ch in FLOOR) for v in (40.0, 70.0)}
    assert floor[40.0] == pytest.approx(0.69, rel=0.10)
    assert floor[70.0] == pytest.approx(0.14, rel=0.20)
    linear = [max(F.linear_run_metrics(runout_case(v), v)[f"{ch}.oor_amplitude"] for ch in FLOOR) for v in SPEEDS]
    assert np.all(np.diff(linear) < 0), linear
