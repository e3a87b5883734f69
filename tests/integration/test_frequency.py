"""The linear frequency-domain path (monorail_exu.linear.path) against the analytic
one-bogie rig, a Monte-Carlo Sperling estimate and the time-domain simulation."""
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import quad

from monorail_exu.analysis.lines import line_amplitude
from monorail_exu.analysis.sperling import sperling_index
from monorail_exu.analysis.sperling_expectation import sperling_expectation
from monorail_exu.config.case import load_case
from monorail_exu.linear import path as F
from monorail_exu.linear.system import LinearSystem
from monorail_exu.model.from_case import track_surfaces_for
from monorail_exu.simulation.metrics import flat_metrics
from monorail_exu.simulation.run import simulate_run

CASES = Path(__file__).resolve().parents[2] / "cases"
SPEEDS = (40.0, 50.0, 60.0, 70.0)
SEEDS = (0, 1, 2, 3)   # per-seed spread of the vertical Sperling index: 0.1-0.6 %
FS = 200.0


def oor_case(seed=1, speed=60.0, **extra):
    changes = {"wheels.out_of_round": [{"tyres": "all", "amplitude_mm": 1.0}], "run.duration_s": 30.0,
               "track.seed": seed, "run.speeds_kmh": [speed]}
    changes.update(extra)
    return load_case(CASES / "chongqing_oor.yaml", changes)


# ---- the one-bogie rig: analytic two-degree-of-freedom transmissibility ---------------
def two_dof(case, speed_kmh, f):
    """Car body half-mass on 2 air springs, bogie on 4 driving tyres plus the vertical
    slip damping of the 6 guide and stabilizing tyres (C_alpha / v each)."""
    v = speed_kmh / 3.6
    mc, mb = 11500.0, 5500.0
    ks, cs = 2 * 4e5, 2 * 2e4
    kt, ct = 4 * case.vehicle.driving_tyre.vertical_stiffness, 4 * 6000.0
    cg = 6 * 5e4 / v
    out = []
    for w in 2 * np.pi * np.asarray(f):
        D = np.array([[-w**2 * mc + 1j * w * cs + ks, -(1j * w * cs + ks)],
                      [-(1j * w * cs + ks), -w**2 * mb + 1j * w * (cs + ct + cg) + ks + kt]])
        out.append(-w**2 * np.linalg.solve(D, [0.0, kt + 1j * w * ct]))
    return np.array(out)


def test_rig_transfer_function_matches_two_dof():
    case = load_case(CASES / "rig_one_bogie.yaml")
    f = np.array([1.0, 2.0, 5.6, 10.0, 20.0])
    expected = two_dof(case, 60.0, f)
    for col, channel in enumerate(("carbody_front_z", "bogie_front_z")):
        H = F.transfer_function(case, 60.0, f, channel)
        assert H.shape == f.shape and np.iscomplexobj(H)
        np.testing.assert_allclose(np.abs(H), np.abs(expected[:, col]), rtol=0.01)
        np.testing.assert_allclose(H, expected[:, col], rtol=0.01)


def test_rig_shaker_lines_match_time_domain():
    """The shaker sines as deterministic lines vs the least-squares line fit of a run."""
    case = load_case(CASES / "rig_one_bogie.yaml")
    run = simulate_run(case, 60.0)
    response = F.linear_response(case, 60.0, [1.0])
    assert [f for f, _ in response.lines] == [1.0, 2.0, 5.6, 10.0, 20.0]
    for f, amp in response.lines:
        for channel in ("carbody_front_z", "bogie_front_z"):
            measured = line_amplitude(run.response[channel], FS, f)
            assert abs(amp[channel]) == pytest.approx(measured, rel=0.01), (f, channel)


def test_transfer_function_tyre_selection_adds_up():
    case = oor_case()
    f = np.array([1.3, 5.6])
    whole = F.transfer_function(case, 60.0, f, "carbody_front_z")
    parts = sum(F.transfer_function(case, 60.0, f, "carbody_front_z", tyres=g)
                for g in ("bogie_front", "bogie_rear"))
    np.testing.assert_allclose(parts, whole, rtol=1e-10)
    names = [f"driving_front_{a}_{s}" for a in (1, 2) for s in ("left", "right")]
    np.testing.assert_allclose(F.transfer_function(case, 60.0, f, "carbody_front_z", tyres=names),
                               F.transfer_function(case, 60.0, f, "carbody_front_z", tyres="bogie_front"))
    with pytest.raises(ValueError, match="unknown tyre selection"):
        F.transfer_function(case, 60.0, f, "carbody_front_z", tyres="bogie_middle")
    with pytest.raises(ValueError, match="unknown channel"):
        F.transfer_function(case, 60.0, f, "carbody_roof_z")


# ---- the linear machinery -----------------------------------------------------------
def test_modal_sweep_equals_direct_solve():
    case = oor_case(**{"track.cross_level": True, "track.width_variation": True})
    channels = ["carbody_front_z", "bogie_rear_z", "carbody_rear_y"]
    modal = LinearSystem(case, 55.0, channels)
    direct = LinearSystem(case, 55.0, channels, method="direct")
    assert modal.method == "modal" and direct.method == "direct"
    profiles = F.track_profiles(case, modal.surfaces)
    assert [p.name for p in profiles] == ["vertical", "cross_level", "alignment", "width_upper", "width_lower"]
    f = np.linspace(0.5, 40.0, 333)
    np.testing.assert_allclose(F._random_psd(modal, profiles, f), F._random_psd(direct, profiles, f),
                               rtol=1e-7, atol=1e-14)
    assert F._metrics(case, modal) == pytest.approx(F._metrics(case, direct), rel=1e-7, abs=1e-12)


def test_profile_variance_equals_band_integral():
    """Convention check: the profile a tyre meets in the time domain (one full period of
    the synthesis) has the variance, and per octave the power, of the one-sided temporal
    PSD S(Omega) 2 pi / v of the linear path."""
    case = oor_case(**{"track.scale": 1.7, "track.cross_level": True})
    speed = 60.0 / 3.6
    surfaces = track_surfaces_for(case, speed, 36.5)
    lo, hi = F._track_band_hz(case, speed)

    def band(kind, f1, f2):
        return quad(lambda f: float(F.temporal_track_psd(case, kind, speed, np.array([f]))[0]), f1, f2,
                    limit=200)[0]

    vertical = 0.5 * (surfaces.running_left.z + surfaces.running_right.z)
    cross = surfaces.running_left.z - surfaces.running_right.z
    alignment = surfaces.guide_upper_left.z
    np.testing.assert_allclose(surfaces.guide_upper_right.z, -alignment)
    np.testing.assert_allclose(surfaces.guide_lower_left.z, alignment)
    dx = surfaces.running_left.x[1] - surfaces.running_left.x[0]
    for z, kind in ((vertical, "vertical"), (cross, "cross_level"), (alignment, "alignment")):
        assert np.var(z) == pytest.approx(band(kind, lo, hi), rel=1e-6)
        # the profile in time, z(v t): its periodogram per octave against the PSD
        spec = np.abs(np.fft.rfft(z)) ** 2 * 2 / z.size ** 2
        f = np.fft.rfftfreq(z.size, dx / speed)
        for f1 in (2.0, 4.0, 8.0, 16.0):
            sel = (f >= f1) & (f < 2 * f1)
            assert spec[sel].sum() == pytest.approx(band(kind, f1, 2 * f1), rel=0.02), (kind, f1)


def _synthetic_psd(f):
    """A car-body-like acceleration PSD, (m/s^2)^2/Hz, band-limited to 1.11-22.2 Hz."""
    w = 2 * np.pi * f
    w1, w2 = 2 * np.pi * 1.25, 2 * np.pi * 5.4
    h1 = w1**2 / np.abs(w1**2 - w**2 + 2j * 0.17 * w1 * w)
    h2 = w2**2 / np.abs(w2**2 - w**2 + 2j * 0.2 * w2 * w)
    g = 3e-2 * w**4 * (1e-3 * h1**2 + 3e-5 * h2**2) / (w**2 + 1)
    return np.where((f > 1.11) & (f < 22.2), g, 0.0)


@pytest.mark.parametrize("line", [0.0, 0.25])
def test_sperling_expectation_matches_monte_carlo(line):
    """E[W] of the GB 5599 estimator (Rayleigh / Rice lines, Gamma approximation of the
    cubic sum) against the mean over 1600 segments of a Gaussian record plus a sine."""
    f0 = 3.737
    grid = F._grid(FS, 1.11, 22.2)
    k, f_k = F._sperling_lines(FS, grid.n_seg)
    ms = F._random_line_ms(grid, _synthetic_psd(grid.f)[None, :], k)[0]
    nu = F._deterministic_line_amplitude(np.array([f0]), np.array([[line]]), f_k, grid.n_seg, FS)[0]
    expected = sperling_expectation(f_k, ms, nu, "vertical")
    of_mean = sperling_expectation(f_k, ms, nu, "vertical", statistic="of_mean")
    # the expected periodogram is 2 S(f_k) / T plus leakage (Fejer's kernel), which
    # lifts the lines near the band edges and far from the 1.25 Hz peak by a few %
    inner = (f_k > 1.5) & (f_k < 21.5)
    np.testing.assert_allclose(ms[inner], 2 * _synthetic_psd(f_k[inner]) / 5.0, rtol=0.08)
    assert np.all(ms[f_k > 22.2] > 0) and np.all(ms[f_k > 23.0] < 1e-3 * ms.max())

    rng = np.random.default_rng(7)
    n = int(1600 * 5.0 * FS)
    f = np.fft.rfftfreq(n, 1.0 / FS)
    c = np.sqrt(_synthetic_psd(f) * f[1] / 4) * (rng.standard_normal(f.size) + 1j * rng.standard_normal(f.size))
    x = np.fft.irfft(n * c, n=n) + line * np.cos(2 * np.pi * f0 * np.arange(n) / FS + 0.3)
    W, segments = sperling_index(x, FS, "vertical", return_segments=True)
    se = segments.std(ddof=1) / np.sqrt(segments.size)
    assert abs(expected - W) < max(3 * se, 0.002 * W), (expected, W, se)
    assert of_mean >= expected
    if line == 0.0:
        # Jensen: W of the expected cubic sum is visibly above the mean of W
        assert of_mean - W > 3 * se


def test_linear_response_matches_metrics():
    case = oor_case()
    metrics = F.linear_run_metrics(case, 60.0)
    f = np.arange(0.5, 40.0, 0.0025)
    response = F.linear_response(case, 60.0, f)
    assert set(response.psd) == {f"{s}_{a}" for s in case.vehicle.sensors for a in "xyz"}
    (f0, amp), = response.lines
    assert f0 == pytest.approx(metrics["oor_frequency_hz"], rel=1e-12)
    for channel in ("carbody_front_z", "bogie_rear_z", "carbody_rear_y"):
        ms = np.trapezoid(response.psd[channel], f) + abs(amp[channel]) ** 2 / 2
        assert np.sqrt(ms) == pytest.approx(metrics[f"{channel}.rms"], rel=2e-3)
        assert abs(amp[channel]) == pytest.approx(metrics[f"{channel}.oor_amplitude"], rel=1e-12, abs=1e-12)
    # the in-phase out-of-round of all tyres: 1 mm under every driving tyre
    H = F.transfer_function(case, 60.0, f0, "carbody_front_z")
    assert abs(amp["carbody_front_z"]) == pytest.approx(1e-3 * abs(H), rel=1e-10)
    # method 2 deflects the tyre as method 1 does, and lengthens the hub-to-contact distance:
    # the vertical line nearly the same, the longitudinal one not
    method2 = F.linear_run_metrics(oor_case(**{"wheels.method": "radius_deviation"}), 60.0)
    assert method2["carbody_front_z.oor_amplitude"] == pytest.approx(metrics["carbody_front_z.oor_amplitude"],
                                                                     rel=0.03)
    # a smooth beam leaves only the line; no out-of-round gives a zero line amplitude
    smooth = F.linear_run_metrics(oor_case(**{"track.scale": 0.0}), 60.0)
    assert smooth["carbody_front_z.rms"] == pytest.approx(abs(amp["carbody_front_z"]) / np.sqrt(2))
    round_wheels = F.linear_run_metrics(oor_case(**{"wheels.out_of_round": []}), 60.0)
    assert round_wheels["bogie_front_z.oor_amplitude"] == 0.0
    assert round_wheels["carbody_front_z.rms"] < metrics["carbody_front_z.rms"]


def test_measured_profile_is_refused(tmp_path):
    csv = tmp_path / "profile.csv"
    csv.write_text("position_m,elevation_m\n0,0\n1000,0\n")
    case = oor_case(**{"track.profile_csv": str(csv)})
    with pytest.raises(ValueError, match="measured profile"):
        F.linear_run_metrics(case, 60.0)


# ---- agreement with the time domain -------------------------------------------------
@pytest.fixture(scope="module")
def time_domain():
    """flat_metrics of simulate_run, per speed and seed (16 runs of 30 s)."""
    out = {}
    for v in SPEEDS:
        for s in SEEDS:
            run = simulate_run(oor_case(s, v), v)
            assert not run.liftoff_s
            out[v, s] = flat_metrics(run.response, run.rolling_circumference_m)
    return out


@pytest.mark.slow
def test_metric_keys_equal_flat_metrics(time_domain):
    linear = F.linear_run_metrics(oor_case(0, 60.0), 60.0)
    assert list(linear) == list(time_domain[60.0, 0])
    assert all(isinstance(x, float) for x in linear.values())


@pytest.mark.slow
@pytest.mark.parametrize("speed", SPEEDS)
def test_agreement_with_time_domain(time_domain, speed):
    linear = F.linear_run_metrics(oor_case(0, speed), speed)
    rows = [time_domain[speed, s] for s in SEEDS]
    for key in ("rolling_circumference_m", "oor_frequency_hz"):
        assert linear[key] == pytest.approx(rows[0][key], rel=1e-9)
    for key in ("carbody_front_z.oor_amplitude", "bogie_front_z.oor_amplitude", "carbody_front_z.sperling"):
        mean = np.mean([r[key] for r in rows])
        assert linear[key] == pytest.approx(mean, rel=0.05), (key, linear[key], mean)
