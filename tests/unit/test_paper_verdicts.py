"""The verdict rules of the study's conclusions on hand-made sweep numbers, and the
seed summary of the readings."""
import pytest

from monorail_exu.paper.reading_sweeps import summarize
from monorail_exu.paper.verdicts import (
    AGREES,
    DISAGREES,
    PARTLY,
    all_verdicts,
    verdict_damping_vs_stiffness,
    verdict_no_effect,
    verdict_reduces_line,
    verdict_w_rise,
    verdict_wavelength,
)

V = (40.0, 50.0, 60.0, 70.0)


def per_speed(*values):
    return dict(zip(V, values))


@pytest.mark.parametrize("rise, verdict", [
    (per_speed(1.5, 1.0, 0.6, 0.3), AGREES),          # rises everywhere, largest at 40
    (per_speed(0.0, 0.01, -0.02, 0.04), DISAGREES),   # rises nowhere (below 0.05)
    (per_speed(0.3, 1.0, 1.6, 0.9), DISAGREES),       # smallest rise at the lowest speed
    (per_speed(1.4, 1.5, 1.6, 1.1), PARTLY),          # rises everywhere, largest at 60
    (per_speed(1.5, 0.0, 0.6, 0.3), PARTLY),          # largest at 40, but no rise at 50
])
def test_w_rise(rise, verdict):
    assert verdict_w_rise(rise)[0] == verdict


@pytest.mark.parametrize("ratio, verdict", [
    (per_speed(0.5, 0.6, 0.9, 0.97), AGREES),
    (per_speed(1.37, 1.24, 1.34, 1.46), DISAGREES),
    (per_speed(1.07, 0.89, 1.02, 1.22), PARTLY),
    (per_speed(0.99, 1.01, 0.995, 1.0), PARTLY),      # no material change anywhere
])
def test_reduces_line(ratio, verdict):
    v, evidence = verdict_reduces_line(ratio, "k_s")
    assert v == verdict and "k_s" in evidence and "at 70" in evidence


@pytest.mark.parametrize("ratio, verdict", [
    (per_speed(0.95, 1.05, 1.08, 0.92), AGREES),
    (per_speed(1.68, 0.70, 0.37, 0.34), DISAGREES),
    (per_speed(0.26, 0.89, 1.06, 0.80), PARTLY),
])
def test_no_effect(ratio, verdict):
    assert verdict_no_effect(ratio, "the bogie mass")[0] == verdict


@pytest.mark.parametrize("wavelength, verdict", [
    (per_speed(2.973, 2.975, 2.974, 2.96), AGREES),
    (per_speed(6.0, 22.0, 1.5, 3.2), DISAGREES),
    (per_speed(2.973, 8.0, 2.974, 2.974), PARTLY),
])
def test_wavelength(wavelength, verdict):
    assert verdict_wavelength(wavelength, 2.9745)[0] == verdict


@pytest.mark.parametrize("damping, stiffness, verdict", [
    (per_speed(1.02, 0.98, 1.01, 1.0), per_speed(1.3, 1.2, 0.7, 1.4), AGREES),
    (per_speed(0.5, 2.0, 0.6, 1.8), per_speed(1.3, 1.2, 0.7, 1.4), DISAGREES),
    (per_speed(1.46, 1.31, 1.20, 1.37), per_speed(1.37, 1.24, 1.34, 1.46), PARTLY),
])
def test_damping_vs_stiffness(damping, stiffness, verdict):
    assert verdict_damping_vs_stiffness(damping, stiffness)[0] == verdict


def test_halving_counts_as_much_as_doubling():
    """|ln 0.5| = |ln 2|: neither is smaller, so a halving damping effect against a
    doubling stiffness effect is not "less" at any speed."""
    assert verdict_damping_vs_stiffness(per_speed(0.5, 0.5, 0.5, 0.5), per_speed(2, 2, 2, 2))[0] == DISAGREES


def test_all_verdicts_names_every_conclusion():
    one = per_speed(0.5, 0.5, 0.5, 0.5)
    scaling = {k: one for k in ("car_body.mass", "bogie.mass", "air_spring.vertical_stiffness",
                                "air_spring.vertical_damping")}
    out = all_verdicts(per_speed(1, 0.8, 0.6, 0.4), scaling, per_speed(2.97, 2.97, 2.97, 2.97), 2.97)
    assert sorted(out) == [1, 2, 3, 4, 5, 6]
    assert [out[k][0] for k in range(1, 7)] == [AGREES, AGREES, AGREES, DISAGREES, AGREES, DISAGREES]


def test_summary_over_seeds():
    rows = [{"reading": "random", "speed_kmh": 40.0, "seed": s, "a": x} for s, x in enumerate((1.0, 2.0, 4.0))]
    rows.append({"reading": "in_phase", "speed_kmh": 40.0, "seed": 0, "a": 3.0})
    out = {r["reading"]: r for r in summarize(rows, ("reading", "speed_kmh"), ("a",))}
    r = out["random"]
    assert r["n_seeds"] == 3 and r["a_mean"] == pytest.approx(7 / 3) and r["a_min"] == 1.0 and r["a_max"] == 4.0
    assert r["a_std"] == pytest.approx(((4 / 3) ** 2 + (1 / 3) ** 2 + (5 / 3) ** 2) ** 0.5 / 2 ** 0.5)
    assert out["in_phase"]["a_std"] == 0.0 and out["in_phase"]["a_mean"] == 3.0
