"""What the diagnosis does not know: physical ranges, resolution, the verdict's rules, the
band the data hold, positions on one track or several, and the slowest samples."""
from __future__ import annotations

from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest
from scipy import signal, stats

from monorail_exu.config.case import Case
from monorail_exu.diagnosis.baseline import MAX_ACCELERATION, usable_channels
from monorail_exu.diagnosis.effects import CATALOGUE
from monorail_exu.diagnosis.effects.fitting import Fit, spectral_resolution
from monorail_exu.diagnosis.effects.wheel import static_deflection_mm
from monorail_exu.diagnosis.gap.nuisance import TRACK_SCALE_MAX, Nuisance
from monorail_exu.diagnosis.records.band import SOURCE_SHARE, held_band, roll_off_hz
from monorail_exu.diagnosis.records.orders import ORDER_SPEED_SHARE, order_samples, resample_to_distance
from monorail_exu.diagnosis.records.pieces import (
    MIN_SPEED_KMH,
    channels_without_own_acceleration,
    moving_own_acceleration,
    moving_stretches,
    own_acceleration,
    without_coherent_own_acceleration,
)
from monorail_exu.diagnosis.records.record import MAX_POSITION_M, position_notes, start_position_of
from monorail_exu.diagnosis.records.welch import measured_psd, welch_grid
from monorail_exu.diagnosis.synth import base_case_dict
from monorail_exu.diagnosis.verdict import judge
from monorail_exu.files.measurement import Measurement
from monorail_exu.response import Response


@pytest.fixture(scope="module")
def case():
    return Case.from_dict(base_case_dict(), "test case")


def _ctx(case, records=()):
    return SimpleNamespace(bank=SimpleNamespace(base_case=case), fit=list(records), holdout=list(records))


def _fit(effect, track_scale=1.0, **parameters):
    return Fit(effect, parameters, Nuisance(track_scale, np.zeros(1)))


# --------------------------------------------------------------------------------------
# physical ranges
# --------------------------------------------------------------------------------------
def test_every_fitted_parameter_has_a_physical_range_with_its_reasoning():
    fitted = {"wheel_oor": {"eccentricity_mm", "rolling_circumference_m"},
              "wheel_polygon": {"order", "amplitude_mm", "rolling_circumference_m"},
              "beam_span": {"span_m", "amplitude_mm"},
              "carbody_flexible_mode": {"frequency_hz", "damping_ratio", "modal_mass_kg"},
              "parameter_mismatch": {"factor"}, "local_defect": {"depth_mm", "length_m"}}
    for name, keys in fitted.items():
        ranges = CATALOGUE[name].ranges
        assert {q.parameter for q in ranges} == keys, name
        assert all(len(q.why) > 20 for q in ranges)


def test_the_runout_range_is_the_reference_tyres_static_deflection(case):
    """The data sheet: R = 0.503 m, static deflection 0.0296 m (docs: the study's tyre)."""
    lo, hi = static_deflection_mm(case)
    assert lo == 0.0 and hi == pytest.approx(29.6, abs=0.3)


@pytest.mark.parametrize("effect, parameters, words", [
    ("local_defect", {"position_m": 120.0, "depth_mm": 73.2, "length_m": 1.0}, ["|depth_mm| = 73.2", "0-50"]),
    ("local_defect", {"position_m": 120.0, "depth_mm": -61.0, "length_m": 1.0}, ["|depth_mm| = -61", "0-50"]),
    ("wheel_oor", {"eccentricity_mm": 35.0, "rolling_circumference_m": 2.97}, ["eccentricity_mm = 35", "0-29.6"]),
    ("wheel_polygon", {"order": 3, "amplitude_mm": 0.5, "rolling_circumference_m": 3.3},
     ["rolling_circumference_m = 3.3"]),
    ("beam_span", {"span_m": 5.0, "amplitude_mm": 2.0}, ["span_m = 5 ", "10-60"]),
    ("beam_span", {"span_m": 20.0, "amplitude_mm": 45.0}, ["amplitude_mm = 45", "0-40"]),
    ("carbody_flexible_mode", {"frequency_hz": 5.2, "damping_ratio": 0.02, "modal_mass_kg": 6000.0},
     ["frequency_hz = 5.2", "6-20"]),
    ("carbody_flexible_mode", {"frequency_hz": 9.0, "damping_ratio": 0.02, "modal_mass_kg": 60000.0},
     ["modal_mass_kg = 6e+04"]),
    ("parameter_mismatch", {"parameter": "air_spring.vertical_stiffness", "factor": 12.0}, ["factor = 12", "0.1-10"]),
])
def test_a_fit_outside_its_range_is_never_a_verdict_and_says_why(case, effect, parameters, words):
    reason = CATALOGUE[effect].why_not_a_verdict(_ctx(case), _fit(effect, **parameters))
    assert reason is not None and "outside its physical range" in reason
    for w in words:
        assert w in reason, reason


def test_a_track_scale_beyond_any_track_class_is_never_a_verdict(case):
    fit = _fit("wheel_oor", track_scale=11.0, eccentricity_mm=3.0, rolling_circumference_m=2.97)
    reason = CATALOGUE["wheel_oor"].why_not_a_verdict(_ctx(case), fit)
    assert f"outside 0-{TRACK_SCALE_MAX:g}" in reason and "11" in reason


# --------------------------------------------------------------------------------------
# resolution
# --------------------------------------------------------------------------------------
class FlatBank:
    """A bank whose baseline is a flat track response, no deterministic content."""

    def __init__(self, case, level):
        self.base_case, self.level = case, level

    def track_band(self, changes, record):
        return np.full((1, record.grid.band_hz.size), self.level)

    def fixed_content(self, changes, record):
        return 0.0


def test_a_line_inside_the_measured_psds_confidence_band_is_not_resolved(case):
    """The criterion against its closed form: a line adding q S at one bin is resolved when
    10 log10(1 + q) reaches the 99.9 % quantile of chi2_nu / nu (nu = 1.8 K), not before."""
    grid = welch_grid(200.0, 25 * 200)
    record = SimpleNamespace(name="r", grid=grid, n_segments=grid.n_segments, channel_index=np.array([0]),
                             band_psd=np.ones((1, grid.band_hz.size)))
    nu = 1.8 * grid.n_segments
    bound = stats.chi2.ppf(0.999, nu) / nu - 1.0
    ctx = SimpleNamespace(bank=FlatBank(case, 1.0), fit=[record], nuisance=Nuisance(1.0, np.zeros(1)))
    reasons = {}
    for q, resolved in ((0.97 * bound, False), (1.03 * bound, True)):
        def line(r, q=q):
            out = np.zeros((1, r.grid.band_hz.size))
            out[0, 40] = q
            return out

        reasons[resolved] = spectral_resolution(ctx, Fit("wheel_polygon", {}, ctx.nuisance, extra=line))
    assert reasons[True] is None
    assert "below what the data resolve" in reasons[False]


# --------------------------------------------------------------------------------------
# the verdict's rules
# --------------------------------------------------------------------------------------
class FixedGap(Fit):
    """A fit whose hold-out gap is given (its reason too, in ``detail``)."""

    def gap(self, bank, records):
        return self.detail["gap"]


def _fits(before, *effects):
    out = [FixedGap("none", {}, Nuisance(1.0, np.zeros(1)), detail={"gap": before})]
    for name, gap, reason in effects:
        out.append(FixedGap(name, {"x": 1.0}, Nuisance(1.0, np.zeros(1)), detail={"gap": gap, "reason": reason}))
    return out


@pytest.fixture
def reasons_from_detail(monkeypatch):
    monkeypatch.setattr(judge, "why_not_a_verdict", lambda ctx, fit: fit.detail.get("reason"))


@pytest.mark.parametrize("before, effects, want", [
    (0.4, [("wheel_oor", 0.1, None)], "none"),                                 # within noise
    (0.8, [("wheel_oor", 0.6, None)], "wheel_oor"),                            # below 1 dB: 0.8 of it is enough
    (0.8, [("wheel_oor", 0.7, None)], "none"),
    (2.0, [("wheel_oor", 0.5, "|depth| outside"), ("beam_span", 0.9, None)], "beam_span"),  # falls to the next
    (2.0, [("wheel_oor", 0.5, "outside"), ("beam_span", 1.9, None)], "unexplained"),
    (2.0, [("wheel_oor", 1.5, None)], "unexplained"),                          # 0.75 of the gap, not halved
    (6.5, [], "unexplained"),
])
def test_the_verdict_is_none_an_admissible_effect_or_unexplained(reasons_from_detail, before, effects, want):
    before_, results, verdict = judge.judge_hypotheses(_ctx(None), _fits(before, *effects))
    verdict, also = judge.final_verdict(results, verdict, [], before_)
    assert verdict.effect == want
    listed = {h.effect: h.as_dict() for h in results}
    for name, _, reason in effects:
        assert listed[name].get("reason") == reason
    if want == "unexplained":
        assert verdict.gap_after == before and verdict.fit.parameters == {} and verdict.score == 0.0


def test_further_effects_may_halve_a_gap_the_verdict_alone_does_not(reasons_from_detail):
    before, results, verdict = judge.judge_hypotheses(_ctx(None), _fits(2.0, ("wheel_oor", 1.4, None)))
    also = [SimpleNamespace(gap_after=0.9, effect="beam_span")]
    assert judge.final_verdict(results, verdict, also, before)[0].effect == "wheel_oor"
    also[0].gap_after = 1.1
    verdict, kept = judge.final_verdict(results, verdict, also, before)
    assert verdict.effect == "unexplained" and kept == []


# --------------------------------------------------------------------------------------
# the band the data hold
# --------------------------------------------------------------------------------------
def _upsampled(source_hz, fs=200.0, seconds=60.0, seed=0):
    """White noise sampled at source_hz, brought to fs by the importer's kind of resampler."""
    from fractions import Fraction

    from monorail_exu.analysis.resampling import anti_alias_filter

    rng = np.random.default_rng(seed)
    x = rng.standard_normal(int(seconds * source_hz))
    ratio = Fraction(fs / source_hz).limit_denominator(1000)
    up, down = ratio.numerator, ratio.denominator
    return signal.resample_poly(x, up, down, window=anti_alias_filter(up, down))


def test_an_upsampled_recording_rolls_off_below_its_source_nyquist():
    fs = 200.0
    x = _upsampled(51.0)
    grid = welch_grid(fs, x.size)
    f_roll = roll_off_hz(grid.frequency_hz, measured_psd(x, fs)[None, :])
    assert 0.40 * 51.0 < f_roll < 0.5 * 51.0


@pytest.mark.parametrize("kind", ["white", "vehicle", "line"])
def test_no_roll_off_in_a_recording_that_holds_its_whole_band(kind):
    """A sensor's flat noise floor, a body's steep fall above its modes (f^-6 above 2 Hz,
    on a noise floor), a line 30 dB over the floor: none is a roll-off."""
    fs = 200.0
    rng = np.random.default_rng(1)
    n = int(60 * fs)
    white = rng.standard_normal(n)
    if kind == "white":
        x = white
    elif kind == "vehicle":
        sos = signal.butter(3, 2.0, fs=fs, output="sos")
        x = 30.0 * signal.sosfilt(sos, rng.standard_normal(n)) + 1e-3 * white
    else:
        t = np.arange(n) / fs
        x = 1e-2 * white + 3.0 * np.sin(2 * np.pi * 15.0 * t)
    grid = welch_grid(fs, n)
    assert roll_off_hz(grid.frequency_hz, measured_psd(x, fs)[None, :]) is None


def test_the_held_band_limits_the_metric_band_and_the_noise_floor_bins():
    fs = 200.0
    x = _upsampled(51.0)
    r = Response(np.arange(x.size) / fs, {"carbody_front_z": x}, 60.0, name="run.csv",
                 metadata={"source_sample_rate_hz": 51.0})
    band = held_band(r, ["carbody_front_z"])
    assert band.top_hz == pytest.approx(min(SOURCE_SHARE * 51.0, band.roll_off_hz))
    grid = welch_grid(fs, x.size, held_hz=band.top_hz)
    assert grid.band_hz[-1] == 20.0
    noise = grid.frequency_hz[grid.noise_band]
    assert noise[0] > 20.0 and noise[-1] <= band.top_hz
    low = welch_grid(fs, x.size, held_hz=SOURCE_SHARE * 30.0)
    assert low.band_hz[-1] <= 13.5 and not low.noise_band.any()
    fallback = low.frequency_hz[low.noise_fallback]
    assert fallback[0] >= 0.8 * 13.5 and fallback[-1] <= 13.5
    plain = welch_grid(fs, x.size)
    assert plain.band_hz[-1] == 20.0 and plain.frequency_hz[plain.noise_band][-1] == 80.0


# --------------------------------------------------------------------------------------
# positions, the slowest samples, absurd values
# --------------------------------------------------------------------------------------
def test_absurd_start_positions_are_no_track_positions():
    runs = [Response(np.arange(10) / 10, {"carbody_front_z": np.zeros(10)}, 40.0, name=f"r{i}.csv",
                     metadata={"start_position_m": x})
            for i, x in enumerate((250.0, 1e300, -2e9))]
    assert [start_position_of(r) for r in runs] == [250.0, None, None]
    notes = position_notes(runs)
    assert len(notes) == 2 and f"{MAX_POSITION_M:g}" in notes[0] and notes[0].startswith("r1.csv")


def test_a_speed_dropout_cuts_the_run_and_a_standstill_is_in_no_record():
    v = np.full(1000, 60.0)
    v[400] = 1e-3                                      # a sensor's dropout
    v[900:] = np.linspace(MIN_SPEED_KMH * 2, 0.0, 100)  # braking to standstill
    stretches = moving_stretches(v, 100)
    assert stretches[0] == (0, 400) and stretches[1][0] == 401
    assert all(np.all(v[a:b] >= MIN_SPEED_KMH) for a, b in stretches)
    assert stretches[1][1] < 1000


def test_the_slowest_samples_do_not_set_the_order_tracking_grid():
    """A dropout to 1e-3 km/h once made the fine grid 1e-5 m (89 GiB for a data set); the
    samples below a tenth of the mean speed are left out, and the grid is the same as
    without the dropout."""
    fs = 200.0
    n = int(20 * fs)
    v = np.full(n, 60.0 / 3.6) * (1 + 0.03 * np.sin(np.arange(n) / fs))
    x = np.sin(2 * np.pi * np.arange(n) / fs * 5.0)
    clean = resample_to_distance(x, fs, v)
    v[1234] = 1e-3 / 3.6
    keep = order_samples(v)
    assert not keep[1234] and keep.sum() == n - 1
    glitch = resample_to_distance(x, fs, v)
    assert glitch.step_m == clean.step_m
    assert abs(glitch.values.size - clean.values.size) <= 2
    assert ORDER_SPEED_SHARE * np.mean(v[keep]) > MIN_SPEED_KMH / 3.6


def test_a_channel_beyond_any_acceleration_is_ignored_with_a_note(case, tmp_path):
    n = 2000
    ok = np.random.default_rng(2).standard_normal(n)
    bad = ok.copy()
    bad[500] = 1e308
    r = Response(np.arange(n) / 200, {"carbody_front_z": ok, "bogie_front_z": bad}, 60.0, name="run.csv")
    per_run, union, notes = usable_channels(Measurement(tmp_path, [r]), case)
    assert per_run == [["carbody_front_z"]] and union == ["carbody_front_z"]
    assert len(notes) == 1 and "bogie_front_z" in notes[0] and f"{MAX_ACCELERATION:g}" in notes[0]
    r = replace(r, channels={"carbody_front_z": bad})
    with pytest.raises(Exception, match="no car-body vertical channel"):
        usable_channels(Measurement(tmp_path, [r]), case)


def test_a_step_to_standstill_gives_the_moving_part_no_acceleration():
    """A run at 60 km/h braking at 0.5 m/s^2 to 20 km/h (hand formula: dv/dt = -0.5 m/s^2
    in the ramp, 0 at constant speed), whose speed column then drops to 0 between two
    samples: the moving part's own acceleration is the hand value to 1e-3 m/s^2 more than
    5 s from the ramp's corners (the 0.5 Hz low-pass rings about them), and the
    longitudinal channel of a car that only rolls on keeps less than 1e-3 m/s^2 of the
    step in the 3 s before it (a low-pass of the whole run put 5.7 m/s^2 there)."""
    fs = 200.0
    t = np.arange(int(60 * fs)) / fs
    v = np.clip(60.0 - 1.8 * np.clip(t - 10.0, 0.0, None), 20.0, None)
    v[t >= 50.0] = 0.0
    ramp_end = 10.0 + 40.0 / 1.8
    a = moving_own_acceleration(v, fs)
    hand = np.where((t > 10.0) & (t < ramp_end), -0.5, 0.0)
    away = (np.abs(t - 10.0) > 5.0) & (np.abs(t - ramp_end) > 5.0) & (t < 50.0)
    assert np.max(np.abs(a[away] - hand[away])) < 1e-3
    assert np.all(a[t >= 50.0] == 0.0)
    still = Response(t, {"carbody_front_x": np.zeros_like(t)}, float(np.mean(v)), name="r", speed_samples_kmh=v)
    x = channels_without_own_acceleration(still, ["carbody_front_x"])["carbody_front_x"]
    assert np.max(np.abs(x[(t > 47.0) & (t < 50.0)])) < 1e-3


def test_the_response_to_the_own_acceleration_is_conditioned_out_and_nothing_else():
    """A speed stepping its acceleration every 0.5 s (a piecewise-linear profile) and a
    channel that follows it through a 5 Hz lag, plus independent noise: at the bins where
    it is coherent at least 90 % of the response is gone; a channel of independent noise
    alone keeps at least 99 % of its bins unchanged, and a constant speed changes nothing."""
    fs, n = 200.0, int(60 * 200)
    rng = np.random.default_rng(4)
    knots = 60.0 + 3.0 * rng.standard_normal(121)
    v = np.interp(np.arange(n) / fs, np.arange(121) * 0.5, knots)          # km/h
    a = np.gradient(v / 3.6) * fs - own_acceleration(v, fs)
    noise = 1e-3 * rng.standard_normal(n)
    response = signal.sosfilt(signal.butter(1, 5.0, fs=fs, output="sos"), a)
    data = {"carbody_front_x": response + noise, "bogie_front_z": noise.copy()}
    channels = list(data)
    psd = np.array([measured_psd(data[c], fs) for c in channels])
    out = without_coherent_own_acceleration(psd, data, v, fs, channels)
    f = welch_grid(fs, n).frequency_hz
    band = (f >= 0.5) & (f <= 20.0)
    flat = measured_psd(noise, fs)
    strong = band & (psd[0] > 100 * flat)
    assert strong.sum() > 20
    removed = 1 - (out[0, strong] - flat[strong]) / (psd[0, strong] - flat[strong])
    assert np.median(removed) > 0.9
    assert np.mean(out[1] == psd[1]) >= 0.99
    assert np.array_equal(without_coherent_own_acceleration(psd, data, np.full(n, 60.0), fs, channels), psd)


class LoudBank:
    """A one-channel bank whose track response, in the band and above it, is given."""

    channels = ["bogie_front_z"]

    def __init__(self, T):
        self.T = T

    def track_band(self, changes, record):
        return self.T(record.grid.band_hz)[None, :]

    def track_noise_band(self, changes, record):
        return self.T(record.grid.frequency_hz[record.grid.noise_band])[None, :]

    def fixed_content(self, changes, record):
        return 0.0


def test_data_far_louder_than_the_baseline_get_their_track_scale():
    """Every channel 9 times larger than the model at scale 1 (its sensor noise too): at
    scale 1 the noise estimate takes the track for noise and no bin is track-dominated;
    the fit restarts from the log ratio without a noise floor and finds the scale within
    5 % (the same data at their own scale: within 1 %)."""
    from monorail_exu.diagnosis.gap.metric import median_ratio
    from monorail_exu.diagnosis.gap.nuisance import fit_nuisance

    def T(f):
        return 1e-2 / (1 + (f / 6.0) ** 4)

    grid = welch_grid(200.0, 30 * 200)
    f = grid.frequency_hz
    for scale in (9.0, 1.1):
        S = (scale ** 2 * T(f) * median_ratio(grid.n_segments) + scale ** 2 * 2e-5)[None, :]
        record = SimpleNamespace(name="r", grid=grid, n_segments=grid.n_segments, channel_index=np.array([0]),
                                 psd=S, band_psd=S[:, grid.band])
        got = fit_nuisance(LoudBank(T), [record], {}).track_scale
        assert got == pytest.approx(scale, rel=0.05 if scale > 2 else 0.01), scale
