"""Known answers of monorail_exu.analysis.running_safety on synthetic tyre forces."""
import numpy as np
import pytest

from monorail_exu.analysis.lines import line_amplitude
from monorail_exu.analysis.running_safety import (
    LOAD_RATIO_PERCENTILE,
    lowpass_forces,
    lowpass_gain,
    running_safety_metrics,
)

FS = 400.0
Q0 = 40000.0
DRIVING = [f"driving_{b}_{a}_{s}" for b in ("front", "rear") for a in (1, 2) for s in ("left", "right")]
SIDE = [f"guide_{b}_{p}_{s}" for b in ("front", "rear") for p in (1, 2) for s in ("left", "right")] + [
    f"stabilizing_{b}_{s}" for b in ("front", "rear") for s in ("left", "right")]


def time(duration_s=20.0, fs=FS):
    return np.arange(int(round(duration_s * fs))) / fs


def test_filter_gain_is_the_butterworth_closed_form():
    t = time(fs=500.0)
    for f, amplitude in ((50.0, 1000.0), (20.0, 1.0), (5.0, 1.0)):
        y = lowpass_forces(amplitude * np.sin(2 * np.pi * f * t), 500.0)
        middle = slice(2000, 8000)
        measured = line_amplitude(y[middle], 500.0, f) / amplitude
        assert measured == pytest.approx(lowpass_gain(f, 500.0), rel=1e-3), f
    # 4th order forward and backward: |H|^2 = 1 / (1 + (tan(pi f/fs) / tan(pi f_c/fs))^8)
    expected_50 = 1.0 / (1.0 + (np.tan(np.pi * 50 / 500) / np.tan(np.pi * 20 / 500)) ** 8)
    assert lowpass_gain(50.0, 500.0) == pytest.approx(expected_50, rel=1e-12)
    assert expected_50 == pytest.approx(5.2e-4, rel=0.01)
    assert lowpass_gain(20.0, 500.0) == pytest.approx(0.5, rel=1e-12)


def ramp_forces(t, ripple_n=0.0):
    """Driving tyres whose load ratios, pooled, are one uniform grid 0.4 i / (8 n - 1):
    tyre m at sample j has ratio 0.4 (8 j + m) / (8 n - 1), above Q0 for even m, below
    for odd m; plus an optional 50 Hz ripple (N) on every tyre."""
    n = t.size
    j = np.arange(n)[:, None]
    m = np.arange(len(DRIVING))[None, :]
    ratio = 0.4 * (8 * j + m) / (8 * n - 1)
    sign = np.where(m % 2 == 0, 1.0, -1.0)
    return Q0 * (1.0 + sign * ratio) + ripple_n * np.cos(2 * np.pi * 50.0 * t)[:, None], ratio


def test_load_ratio_max_and_percentile():
    t = time()
    q, ratio = ramp_forces(t)
    record = slice(400, t.size - 400)                        # 1 s away from either end
    out = running_safety_metrics(q, FS, DRIVING, np.full(8, Q0), record)
    pooled = ratio[record]
    lo, hi = pooled.min(), pooled.max()                      # a uniform grid from lo to hi
    assert out["driving_tyre_load_ratio_max"] == pytest.approx(hi, rel=1e-9)
    assert out["driving_tyre_load_ratio_p9985"] == pytest.approx(lo + LOAD_RATIO_PERCENTILE / 100 * (hi - lo),
                                                                 rel=1e-9)
    assert hi == pytest.approx(0.4 * (8 * (t.size - 400) - 1) / (8 * t.size - 1))


def test_load_ratio_is_filtered():
    t = time()
    ripple = 0.3 * Q0
    q, ratio = ramp_forces(t, ripple)
    record = slice(400, t.size - 400)
    out = running_safety_metrics(q, FS, DRIVING, np.full(8, Q0), record)
    unfiltered = np.max(np.abs(q[record] - Q0) / Q0)
    assert unfiltered > 0.65
    hi = ratio[record].max()
    assert abs(out["driving_tyre_load_ratio_max"] - hi) <= 0.3 * lowpass_gain(50.0, FS) + 1e-9


def test_load_transfer_pairs_left_and_right_of_one_axle():
    factors = {"front_1": (1.5, 1.5), "front_2": (1.2, 0.8), "rear_1": (1.1, 0.9), "rear_2": (1.0, 1.0)}
    names = list(reversed(DRIVING))                          # the order of the columns does not matter
    row = [Q0 * factors[n[len("driving_"):n.rindex("_")]][0 if n.endswith("left") else 1] for n in names]
    q = np.tile(row, (800, 1))
    out = running_safety_metrics(q, FS, names, np.full(8, Q0))
    # 0.2 = (1.2 - 0.8) / 2; pairing front_1_left with front_2_right would give 0.7 / 2.3
    assert out["load_transfer_ratio_max"] == pytest.approx(0.2, rel=1e-12)
    assert out["driving_tyre_load_ratio_max"] == pytest.approx(0.5, rel=1e-12)


def test_side_tyre_force_ranges():
    t = time()
    n_guide = 8
    guide = 5000.0 + 800.0 * np.sin(2 * np.pi * 2.0 * t)[:, None] * np.where(np.arange(n_guide) % 2, -1, 1)
    guide = guide + 500.0 * np.cos(2 * np.pi * 50.0 * t)[:, None]        # zero at the 2 Hz peaks
    stab = 5000.0 + 300.0 * np.sin(2 * np.pi * 1.0 * t)[:, None] * np.ones(4)
    q = np.column_stack([guide, stab])
    out = running_safety_metrics(q, FS, SIDE, np.full(12, 5000.0), slice(400, t.size - 400))
    g2, g1 = lowpass_gain(2.0, FS), lowpass_gain(1.0, FS)
    assert out["guide_tyre_force_max_n"] == pytest.approx(5000 + 800 * g2, abs=0.5)
    assert out["guide_tyre_force_min_n"] == pytest.approx(5000 - 800 * g2, abs=0.5)
    assert out["stabilizing_tyre_force_max_n"] == pytest.approx(5000 + 300 * g1, abs=0.05)
    assert out["stabilizing_tyre_force_min_n"] == pytest.approx(5000 - 300 * g1, abs=0.05)
    assert "driving_tyre_load_ratio_max" not in out and "load_transfer_ratio_max" not in out


def test_unloaded_time_is_the_union_over_tyres_within_the_record():
    q = np.full((1000, 8), Q0)
    q[100:200, 0] = 0.0
    q[150:300, 5] = 0.0
    q[900:950, 3] = 0.0                                      # outside the record
    out = running_safety_metrics(q, FS, DRIVING, np.full(8, Q0), slice(0, 250))
    assert out["tyre_unloaded_s"] == pytest.approx(150 / FS, rel=1e-12)
    assert running_safety_metrics(q, FS, DRIVING, np.full(8, Q0))["tyre_unloaded_s"] == pytest.approx(250 / FS)


def test_bad_input_is_refused():
    with pytest.raises(ValueError, match="sampling rate of at least 100 Hz"):
        running_safety_metrics(np.full((100, 8), Q0), 50.0, DRIVING, np.full(8, Q0))
    with pytest.raises(ValueError, match="shape"):
        running_safety_metrics(np.full((100, 7), Q0), FS, DRIVING, np.full(8, Q0))
