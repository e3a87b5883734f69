"""Known-answer tests of the track inputs (FRA spectra, profiles, beam surfaces)."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.signal import welch

from monorail_exu.errors import CaseError
from monorail_exu.inputs.fra_spectra import FRA_CLASSES, band_variance, fra_psd
from monorail_exu.inputs.profile import Profile
from monorail_exu.inputs.profile_csv import read_profile_csv
from monorail_exu.inputs.random_profile import generate_profile
from monorail_exu.inputs.track_surfaces import SURFACES, TrackSurfaces, build_track_surfaces

BAND = (0.5, 10.0)
OM_LO, OM_HI = 2 * math.pi / BAND[1], 2 * math.pi / BAND[0]


# --------------------------------------------------------------------------- spectra
def test_class_table():
    assert set(FRA_CLASSES) == set(range(1, 7))
    expected = {"A_v": 0.0339, "A_a": 0.0339, "Omega_s": 0.4380, "Omega_c": 0.8245}
    assert FRA_CLASSES[6] == expected


def test_psd_class6_hand_values():
    # Omega = 1 rad/m, Omega_c^2 = 0.8245^2 = 0.67980, Omega_s^2 = 0.4380^2 = 0.191844
    # vertical: 0.25*0.0339*0.67980/(1*1.67980) = 3.42967e-3 cm^2/(rad/m)
    assert fra_psd(1.0, "vertical", 6) == pytest.approx(3.42967e-7, rel=1e-4)
    assert fra_psd(1.0, "alignment", 6) == pytest.approx(3.42967e-7, rel=1e-4)
    # cross level: 4*0.25*0.0339*0.67980/(1.67980*1.191844) = 1.15108e-2 cm^2/(rad/m)
    assert fra_psd(1.0, "cross_level", 6) == pytest.approx(1.15108e-6, rel=1e-4)
    # Omega = 2 rad/m, vertical: 0.25*0.0339*0.67980/(4*4.67980) = 3.07777e-4 cm^2/(rad/m)
    assert fra_psd(2.0, "vertical", 6) == pytest.approx(3.07777e-8, rel=1e-4)
    # class 1 alignment at 1 rad/m: 0.25*3.3634*0.67980/1.67980 = 0.340282 cm^2/(rad/m)
    assert fra_psd(1.0, "alignment", 1) == pytest.approx(3.40282e-5, rel=1e-4)


def test_psd_vectorised_and_rejects():
    om = np.array([0.5, 1.0, 5.0])
    s = fra_psd(om, "vertical", 6)
    assert s.shape == (3,) and np.all(np.diff(s) < 0)
    with pytest.raises(ValueError):
        fra_psd(1.0, "gauge", 6)
    with pytest.raises(ValueError):
        fra_psd(1.0, "vertical", 7)
    with pytest.raises(ValueError):
        fra_psd(-1.0, "vertical", 6)


@pytest.mark.parametrize(
    "kind, sigma_mm", [("vertical", 0.64), ("alignment", 0.64), ("cross_level", 1.14)]
)
def test_band_sigma_class6(kind, sigma_mm):
    assert math.sqrt(band_variance(kind, 6, BAND)) * 1e3 == pytest.approx(sigma_mm, abs=0.01)


def test_band_sigma_table_and_scale():
    # docs/references.md §3, vertical / alignment, classes 1 and 5
    assert math.sqrt(band_variance("vertical", 1)) * 1e3 == pytest.approx(3.80, abs=0.01)
    assert math.sqrt(band_variance("alignment", 1)) * 1e3 == pytest.approx(6.33, abs=0.01)
    assert math.sqrt(band_variance("vertical", 5)) * 1e3 == pytest.approx(1.58, abs=0.01)
    assert band_variance("vertical", 6, scale=2.0) == pytest.approx(4 * band_variance("vertical", 6))


# --------------------------------------------------------------------------- profiles
@pytest.mark.parametrize("track_class", [1, 3, 6])
@pytest.mark.parametrize("kind", ["vertical", "alignment", "cross_level"])
@pytest.mark.parametrize("seed", [0, 7, 12345])
def test_profile_variance_equals_band_integral(kind, track_class, seed):
    p = generate_profile(kind, track_class, 300.0, seed, BAND, scale=1.3)
    ratio = np.var(p.z) / band_variance(kind, track_class, BAND, scale=1.3)
    assert ratio == pytest.approx(1.0, abs=0.05)
    assert abs(np.mean(p.z)) < 1e-12


def test_profile_variance_other_band():
    p = generate_profile("vertical", 6, 120.0, 3, (1.0, 30.0), dx=0.1)
    assert np.var(p.z) / band_variance("vertical", 6, (1.0, 30.0)) == pytest.approx(1.0, abs=0.05)


def test_profile_grid():
    p = generate_profile("vertical", 6, 123.4, 1, start_m=100.0)
    dx = np.diff(p.x)
    assert p.x[0] == 100.0
    assert np.allclose(dx, 0.05)
    assert p.x[-1] - p.x[0] >= 123.4
    n = len(p.x)
    assert n & (n - 1) == 0 and n * 0.05 >= 2 * 123.4
    assert p.period == pytest.approx(n * 0.05)


def test_welch_psd_matches_fra():
    dx = 0.05
    p = generate_profile("vertical", 6, 3000.0, 11, BAND, dx=dx)
    n_cyc, g = welch(p.z, fs=1 / dx, nperseg=4096)  # one-sided, m^2/(cycles/m)
    om, s_est = 2 * np.pi * n_cyc, g / (2 * np.pi)  # -> rad/m, m^2/(rad/m)
    sel = (om > 1.2 * OM_LO) & (om < 0.8 * OM_HI)
    log_ratio = np.log(s_est[sel] / fra_psd(om[sel], "vertical", 6))
    assert sel.sum() > 50
    assert abs(math.exp(np.mean(log_ratio)) - 1.0) < 0.3


def test_no_content_outside_band():
    p = generate_profile("alignment", 6, 400.0, 5, BAND)
    spec = np.abs(np.fft.rfft(p.z))
    om = 2 * np.pi * np.fft.rfftfreq(len(p.z), d=0.05)
    inside = (om > OM_LO) & (om < OM_HI)
    assert spec[inside].max() > 0
    assert spec[~inside].max() < 1e-9 * spec[inside].max()


def test_scale_multiplies_amplitude():
    a = generate_profile("vertical", 6, 100.0, 2)
    b = generate_profile("vertical", 6, 100.0, 2, scale=2.5)
    assert np.allclose(b.z, 2.5 * a.z, rtol=0, atol=1e-15)


def test_seed_reproducible_and_distinct():
    a = generate_profile("vertical", 6, 200.0, 42)
    b = generate_profile("vertical", 6, 200.0, 42)
    c = generate_profile("vertical", 6, 200.0, 43)
    assert np.array_equal(a.x, b.x) and np.array_equal(a.z, b.z)
    assert not np.allclose(a.z, c.z)


def test_kinds_from_one_seed_independent():
    # class 6 has A_v == A_a: with shared phases the two profiles would coincide
    for seed in (1, 2, 3):
        v = generate_profile("vertical", 6, 2000.0, seed)
        a = generate_profile("alignment", 6, 2000.0, seed)
        w = generate_profile("alignment", 6, 2000.0, seed, stream="width_upper")
        assert abs(np.corrcoef(v.z, a.z)[0, 1]) < 0.15
        assert abs(np.corrcoef(a.z, w.z)[0, 1]) < 0.15


def test_slope_is_derivative_of_value():
    p = generate_profile("vertical", 6, 100.0, 9)
    xq = np.random.default_rng(0).uniform(1.0, 99.0, 200)
    h = 1e-5
    fd = (p.value(xq + h) - p.value(xq - h)) / (2 * h)
    assert np.allclose(p.slope(xq), fd, rtol=0, atol=1e-6 * np.std(p.slope(xq)) + 1e-12)
    # continuity of the slope at a knot, and interpolation through the samples
    xk = p.x[500]
    assert p.slope(xk - 1e-9) == pytest.approx(p.slope(xk + 1e-9), abs=1e-9)
    assert np.allclose(p.value(p.x[:1000]), p.z[:1000], atol=1e-15)
    assert isinstance(p.value(3.0), float) and isinstance(p.slope(3.0), float)


def test_periodic_continuation():
    p = generate_profile("vertical", 6, 50.0, 4)
    assert p.value(p.x[0] + p.period + 1.234) == pytest.approx(p.value(p.x[0] + 1.234), abs=1e-12)


def test_generate_rejects():
    with pytest.raises(ValueError, match="dx"):
        generate_profile("vertical", 6, 100.0, 1, BAND, dx=0.3)
    with pytest.raises(ValueError):
        generate_profile("vertical", 6, -1.0, 1)
    with pytest.raises(ValueError):
        generate_profile("vertical", 6, 100.0, -1)
    with pytest.raises(ValueError):
        generate_profile("vertical", 6, 100.0, 1, (10.0, 0.5))


# --------------------------------------------------------------------------- CSV reader
HDR = "position_m,elevation_m\n"


def _write(tmp_path, text, name="profile.csv"):
    f = tmp_path / name
    f.write_text(text)
    return f


def test_read_csv_nonuniform(tmp_path):
    f = _write(tmp_path, "position_m,elevation_m\n0.0,0.001\n0.3,0.002\n1.0,-0.001\n2.5,0.0\n")
    p = read_profile_csv(f)
    assert np.array_equal(p.x, [0.0, 0.3, 1.0, 2.5])
    assert np.allclose(p.value(p.x), [0.001, 0.002, -0.001, 0.0])
    assert p.period is None
    with pytest.raises(ValueError, match="covers"):
        p.value(3.0)


def test_read_csv_short_header(tmp_path):
    p = read_profile_csv(_write(tmp_path, "position,elevation\r\n0,0\r\n1,0.5\r\n"))
    assert p.value(0.5) == pytest.approx(0.25)


@pytest.mark.parametrize(
    "text, message",
    [
        ("", "profile.csv: empty file"),
        ("x,z\n0,0\n1,0\n", "profile.csv: line 1: expected header"),
        ("position_m,elevation_m\n0,0\n1,0,3\n", "profile.csv: line 3: expected 2 columns"),
        (HDR + "0,0\n1,abc\n", "profile.csv: line 3: elevation 'abc' is not a number"),
        (HDR + "0,0\nnan,0\n", "profile.csv: line 3: position 'nan' is not finite"),
        (HDR + "0,0\n1,0\n\n1,0\n", "profile.csv: line 5: position not increasing"),
        ("position_m,elevation_m\n0,0\n", "profile.csv: needs at least 2 data lines"),
    ],
)
def test_read_csv_errors(tmp_path, monkeypatch, text, message):
    monkeypatch.chdir(tmp_path)
    _write(tmp_path, text)
    with pytest.raises(CaseError) as err:
        read_profile_csv("profile.csv")
    assert str(err.value).startswith(message)
    assert "\n" not in str(err.value)


def test_read_csv_line_12(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    rows = [f"{0.1 * i:.1f},0.0" for i in range(10)] + ["0.5,0.0"]
    _write(tmp_path, "position_m,elevation_m\n" + "\n".join(rows) + "\n")
    with pytest.raises(CaseError, match=r"^profile\.csv: line 12: position not increasing"):
        read_profile_csv("profile.csv")


def test_read_csv_missing_file(tmp_path):
    with pytest.raises(CaseError, match="cannot read"):
        read_profile_csv(tmp_path / "nope.csv")


# --------------------------------------------------------------------------- surfaces
def test_default_surfaces_signs():
    ts = build_track_surfaces(200.0, 8)
    z_v = generate_profile("vertical", 6, 200.0, 8)
    y_a = generate_profile("alignment", 6, 200.0, 8)
    xq = np.linspace(0.0, 200.0, 301)
    for s in ("running_left", "running_right"):
        val, slope = ts.displacement(s, xq)
        assert np.allclose(val, z_v.value(xq)) and np.allclose(slope, z_v.slope(xq))
    for s in ("guide_upper_left", "guide_lower_left"):
        val, slope = ts.displacement(s, xq)
        assert np.allclose(val, y_a.value(xq)) and np.allclose(slope, y_a.slope(xq))
    for s in ("guide_upper_right", "guide_lower_right"):
        val, slope = ts.displacement(s, xq)
        assert np.allclose(val, -y_a.value(xq)) and np.allclose(slope, -y_a.slope(xq))
    assert np.std(y_a.value(xq)) > 1e-4


def test_flat_surfaces():
    ts = TrackSurfaces()
    assert ts.displacement("running_left", 3.0) == (0.0, 0.0)
    val, slope = ts.displacement("guide_lower_right", np.zeros(4))
    assert val.shape == (4,) and not val.any() and not slope.any()
    ts = build_track_surfaces(50.0, 1, vertical=False, alignment=False)
    assert all(ts.profile(s) is None for s in SURFACES)
    with pytest.raises(ValueError):
        ts.displacement("running_centre", 0.0)


def test_cross_level_and_width():
    ts = build_track_surfaces(150.0, 5, cross_level=True, width_variation=True)
    z_v = generate_profile("vertical", 6, 150.0, 5)
    c = generate_profile("cross_level", 6, 150.0, 5)
    w_u = generate_profile("alignment", 6, 150.0, 5, stream="width_upper")
    w_l = generate_profile("alignment", 6, 150.0, 5, stream="width_lower")
    y_a = generate_profile("alignment", 6, 150.0, 5)
    xq = np.linspace(0.0, 150.0, 201)
    left = ts.displacement("running_left", xq)[0]
    right = ts.displacement("running_right", xq)[0]
    assert np.allclose(left - right, c.value(xq))
    assert np.allclose(0.5 * (left + right), z_v.value(xq))
    for level, w in (("upper", w_u), ("lower", w_l)):
        lv = ts.displacement(f"guide_{level}_left", xq)[0]
        rv = ts.displacement(f"guide_{level}_right", xq)[0]
        assert np.allclose(lv + rv, w.value(xq))  # width: both sides outward by w/2
        assert np.allclose(lv - rv, 2 * y_a.value(xq))  # alignment: opposite signs


def test_measured_profile_replaces_vertical(tmp_path):
    x = np.linspace(0.0, 60.0, 241)
    z = 1e-3 * np.sin(2 * np.pi * x / 7.0)
    f = tmp_path / "m.csv"
    rows = "".join(f"{float(a)!r},{float(b)!r}\n" for a, b in zip(x, z))
    f.write_text(HDR + rows)
    prof = read_profile_csv(f)
    ts = build_track_surfaces(50.0, 1, profile=prof, alignment=False)
    assert ts.running_left is prof
    xq = np.linspace(0.0, 50.0, 11)
    assert np.allclose(ts.displacement("running_right", xq)[0], prof.value(xq))
    ts = build_track_surfaces(50.0, 1, profile=prof, cross_level=True, alignment=False)
    c = generate_profile("cross_level", 6, 50.0, 1)
    d = ts.displacement("running_left", xq)[0] - ts.displacement("running_right", xq)[0]
    assert np.allclose(d, c.value(xq), atol=2e-6)
    with pytest.raises(CaseError, match="covers"):
        build_track_surfaces(80.0, 1, profile=prof)


def test_profile_validation():
    with pytest.raises(ValueError):
        Profile(x=np.array([0.0, 1.0, 1.0]), z=np.zeros(3))
    with pytest.raises(ValueError):
        Profile(x=np.array([0.0, 1.0]), z=np.zeros(3))
