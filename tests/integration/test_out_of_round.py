"""Wheel out-of-round, both methods of the study: frequency v / C, agreement, lift-off."""
import numpy as np
import pytest

from monorail_exu.analysis.lines import line_amplitude
from monorail_exu.analysis.spectra import amplitude_spectrum, dominant_peak
from monorail_exu.config.case import load_case
from monorail_exu.simulation.run import simulate_run
from tests.conftest import CASES, short

SPEEDS = (40.0, 50.0, 60.0, 70.0)
C_HAND = 2 * np.pi * (0.503 - 0.0296)   # 2.974 m


def oor_case(method: str, amplitude_mm: float = 6.0, **extra):
    changes = short({"wheels.method": method,
                     "wheels.out_of_round": [{"tyres": "all", "amplitude_mm": amplitude_mm}]}, duration=10.0)
    changes.update(extra)
    return load_case(CASES / "chongqing_oor.yaml", changes)


@pytest.fixture(scope="module")
def runs():
    out = {}
    for method in ("equivalent_irregularity", "radius_deviation"):
        case = oor_case(method)
        out[method] = {v: simulate_run(case, v) for v in SPEEDS}
    return out


@pytest.mark.parametrize("method", ["equivalent_irregularity", "radius_deviation"])
@pytest.mark.parametrize("speed", SPEEDS)
def test_dominant_bogie_frequency_is_v_over_c(runs, method, speed):
    r = runs[method][speed].response
    f, a = amplitude_spectrum(r["bogie_front_z"], r.sample_rate_hz, window="hann")
    f_dom, _ = dominant_peak(f, a, fmin=0.5, fmax=40.0)
    assert f_dom == pytest.approx(speed / 3.6 / C_HAND, rel=0.01)
    assert runs[method][speed].rolling_circumference_m == pytest.approx(C_HAND, rel=1e-4)


@pytest.mark.parametrize("speed", SPEEDS)
def test_two_methods_agree(runs, speed):
    f0 = speed / 3.6 / C_HAND
    for channel in ("bogie_front_z", "carbody_front_z"):
        a1 = line_amplitude(runs["equivalent_irregularity"][speed].response[channel], 200.0, f0)
        a2 = line_amplitude(runs["radius_deviation"][speed].response[channel], 200.0, f0)
        assert a2 == pytest.approx(a1, rel=0.10), channel


def test_six_mm_keeps_contact_but_unloads_the_tyres(runs):
    """6 mm at 60 km/h, near the bogie bounce (5.4 Hz): contact is kept, but the
    driving tyres' load swings by about half of its static 41.7 kN."""
    result = runs["equivalent_irregularity"][60.0]
    assert result.liftoff_s == {}
    low = min(f.min() for k, f in result.forces.items() if k.startswith("driving_"))
    assert 0.0 < low < 0.75 * 41692.0


def test_larger_eccentricity_lift_off_is_reported(tmp_path):
    import json

    from monorail_exu.cli.main import main

    case = CASES / "chongqing_oor.yaml"
    out = tmp_path / "big"
    assert main(["run", str(case), "--out", str(out), "--quiet", "--set", "run.speeds_kmh=[60]",
                 "--set", "run.duration_s=10", "--set", "run.run_in_s=3",
                 "--set", "wheels.out_of_round=[{tyres: all, amplitude_mm: 15}]"]) == 0
    lift = json.loads((out / "metrics.json").read_text())["runs"]["run_60kmh.csv"]["tyre_liftoff_s"]
    assert set(lift) == {f"driving_{b}_{a}_{s}" for b in ("front", "rear") for a in (1, 2) for s in ("left", "right")}
    assert all(0.0 < t < 10.0 for t in lift.values())


def test_heavier_car_body_rolls_on_a_smaller_circumference():
    light = load_case(CASES / "chongqing_oor.yaml")
    heavy = light.with_overrides({"scale.car_body.mass": 1.5})
    r_heavy = heavy.vehicle.rolling_radius
    # hand: static load (1.5 * 23000 / 2 + 5500) g / 4 over the tyre stiffness
    expected = 0.503 - (1.5 * 23000 / 2 + 5500) * 9.81 / 4 / 1408530.0
    assert r_heavy == pytest.approx(expected, rel=1e-9)
    assert heavy.vehicle.rolling_circumference < light.vehicle.rolling_circumference
