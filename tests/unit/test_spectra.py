"""Known answers of monorail_exu.analysis.spectra (and the spectrum plots)."""
import numpy as np
import pytest
from matplotlib.figure import Figure

from monorail_exu.analysis import (
    Spectrum,
    amplitude_spectrum,
    dominant_peak,
    order_spectrum,
    plot_amplitude_spectrum,
    plot_psd,
    plot_stft,
    stft,
    wavelength,
    welch_psd,
    welch_segment_count,
)

FS = 100.0
CIRCUMFERENCE = 2.974  # m, rolling circumference of the reference tyre (2 pi 0.4734 m)


def sine(frequency_hz, duration_s=10.0, fs=FS, amplitude=1.0, phase=0.3):
    t = np.arange(int(round(duration_s * fs))) / fs
    return amplitude * np.sin(2 * np.pi * frequency_hz * t + phase)


# ---- amplitude spectrum -------------------------------------------------------------
@pytest.mark.parametrize("window", ["boxcar", "hann"])
def test_unit_sine_at_bin_frequency_has_amplitude_one(window):
    f, a = amplitude_spectrum(sine(2.0), FS, window=window)
    k = np.argmin(np.abs(f - 2.0))
    assert f[k] == pytest.approx(2.0, abs=1e-12)
    assert a[k] == pytest.approx(1.0, abs=1e-9)
    # everything else is leakage-free for boxcar, only the two neighbours for hann
    others = np.delete(a, [k - 1, k, k + 1] if window == "hann" else [k])
    assert others.max() < 1e-9


def test_hann_half_bin_scalloping_loss():
    # sine half a line off the grid: Hann reads sinc(0.5)/(1 - 0.25) = 0.8488
    f, a = amplitude_spectrum(sine(2.05), FS, window="hann")
    assert a.max() == pytest.approx(np.sinc(0.5) / 0.75, rel=1e-3)


def test_amplitude_spectrum_dc_and_nyquist_are_not_doubled():
    n = 1000
    x = 0.25 + 0.5 * np.cos(np.pi * np.arange(n))  # offset and a Nyquist cosine
    f, a = amplitude_spectrum(x, FS, detrend=False)
    assert a[0] == pytest.approx(0.25, abs=1e-12)
    assert f[-1] == pytest.approx(FS / 2)
    assert a[-1] == pytest.approx(0.5, abs=1e-12)
    _, a_detrended = amplitude_spectrum(x, FS)
    assert a_detrended[0] == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("kwargs, message", [
    ({"window": "hamming"}, "window"),
    ({"detrend": "quadratic"}, "detrend"),
])
def test_amplitude_spectrum_rejects_bad_options(kwargs, message):
    with pytest.raises(ValueError, match=message):
        amplitude_spectrum(sine(2.0), FS, **kwargs)


@pytest.mark.parametrize("x, fs", [
    (np.ones((10, 2)), FS), ([1.0], FS), ([1.0, np.nan, 2.0], FS),
    (np.ones(10), 0.0), (np.ones(10), -5), (np.ones(10), np.inf), (np.ones(10), "100"),
])
def test_amplitude_spectrum_rejects_bad_input(x, fs):
    with pytest.raises(ValueError):
        amplitude_spectrum(x, fs)


# ---- Welch PSD ----------------------------------------------------------------------
def test_welch_psd_of_white_noise_integrates_to_variance():
    rng = np.random.default_rng(1)
    x = rng.normal(0.0, 0.7, 60_000)
    spec = welch_psd(x, FS, segment_s=4.0, overlap=0.5)
    df = spec.frequency_hz[1] - spec.frequency_hz[0]
    assert np.sum(spec.values) * df == pytest.approx(np.var(x), rel=0.02)
    # flat one-sided level: variance / (fs/2)
    assert np.median(spec.values[5:-5]) == pytest.approx(0.49 / 50.0, rel=0.05)


def test_welch_psd_of_sine_integrates_to_variance_and_unpacks():
    x = sine(7.3, duration_s=60.0, amplitude=2.0)
    f, psd = welch_psd(x, FS)
    df = f[1] - f[0]
    assert df == pytest.approx(0.25)
    assert np.sum(psd) * df == pytest.approx(2.0**2 / 2, rel=0.02)
    assert f[np.argmax(psd)] == pytest.approx(7.3, abs=df)


def test_welch_segment_count_matches_formula_and_spectrum():
    assert welch_segment_count(6000, FS, 4.0, 0.5) == 29
    assert welch_segment_count(6000, FS, 4.0, 0.0) == 15
    assert welch_segment_count(400, FS, 4.0, 0.75) == 1
    spec = welch_psd(np.random.default_rng(2).normal(size=6000), FS, 4.0, 0.5)
    assert isinstance(spec, Spectrum)
    assert spec.n_segments == 29


def test_welch_rejects_short_record_and_bad_overlap():
    with pytest.raises(ValueError, match="at least 400 samples"):
        welch_psd(np.ones(399), FS, segment_s=4.0)
    with pytest.raises(ValueError, match="overlap"):
        welch_psd(np.ones(1000), FS, overlap=1.0)
    with pytest.raises(ValueError, match="n must be"):
        welch_segment_count(0, FS)


# ---- STFT ---------------------------------------------------------------------------
def test_stft_reads_peak_amplitude_in_every_column():
    x = sine(5.0, duration_s=30.0, amplitude=0.3)
    t, f, a = stft(x, FS, window_s=2.0, overlap=0.75)
    assert a.shape == (f.size, t.size)
    assert f[1] - f[0] == pytest.approx(0.5)
    assert t[0] == pytest.approx(1.0) and t[-1] == pytest.approx(29.0)
    assert np.diff(t) == pytest.approx(np.full(t.size - 1, 0.5))
    k = np.argmin(np.abs(f - 5.0))
    np.testing.assert_allclose(a[k], 0.3, atol=1e-9)


def test_stft_follows_a_frequency_step():
    x = np.concatenate([sine(3.0, 10.0), sine(8.0, 10.0)])
    t, f, a = stft(x, FS, window_s=2.0)
    ridge = f[np.argmax(a, axis=0)]
    assert np.all(ridge[t < 9.0] == 3.0)
    assert np.all(ridge[t > 11.0] == 8.0)


def test_stft_rejects_record_shorter_than_window():
    with pytest.raises(ValueError, match="at least 200 samples"):
        stft(np.ones(150), FS, window_s=2.0)


# ---- dominant peak ------------------------------------------------------------------
@pytest.mark.parametrize("offset_bins", [0.0, 0.1, 0.3, 0.5, 0.7])
def test_dominant_peak_sub_bin_accuracy_on_hann_spectrum(offset_bins):
    f0 = 5.0 + 0.1 * offset_bins  # lines every 0.1 Hz
    f, a = amplitude_spectrum(sine(f0), FS, window="hann")
    peak_f, peak_a = dominant_peak(f, a)
    assert peak_f == pytest.approx(f0, abs=0.002)  # 2 % of a line spacing
    assert peak_a == pytest.approx(1.0, rel=0.04)
    # Gaussian interpolation: same frequency from the squared spectrum (a PSD)
    assert dominant_peak(f, a**2)[0] == pytest.approx(peak_f, abs=1e-12)


@pytest.mark.parametrize("offset_bins", [0.2, 0.3, 0.4])
def test_dominant_peak_beats_the_bin_on_boxcar_spectrum(offset_bins):
    # rectangular window: Gaussian interpolation is biased (<= 0.2 line), still better
    f0 = 5.0 + 0.1 * offset_bins
    f, a = amplitude_spectrum(sine(f0), FS)
    error = abs(dominant_peak(f, a)[0] - f0)
    assert error < 0.02
    assert error < 0.7 * abs(f[np.argmax(a)] - f0)


def test_dominant_peak_band_limits_and_edges():
    f = np.arange(10.0)
    v = np.array([9.0, 1, 2, 5, 2, 1, 1, 3, 8, 1])
    assert dominant_peak(f, v)[0] == 0.0  # first line: no interpolation
    pf, pv = dominant_peak(f, v, fmin=1.0, fmax=6.0)
    assert pf == pytest.approx(3.0, abs=1e-12) and pv == pytest.approx(5.0)
    pf, _ = dominant_peak(f, v, fmin=6.5)
    assert 7.5 < pf < 8.5
    with pytest.raises(ValueError, match="no spectral line"):
        dominant_peak(f, v, fmin=20.0)
    with pytest.raises(ValueError, match="shape"):
        dominant_peak(f, v[:-1])


# ---- wavelength and order spectrum --------------------------------------------------
def test_wavelength_of_the_oor_line():
    assert wavelength(60 / 3.6, 5.603) == pytest.approx(2.9745, abs=1e-3)
    np.testing.assert_allclose(wavelength(np.array([10.0, 20.0]), 5.0), [2.0, 4.0])
    with pytest.raises(ValueError, match="speed"):
        wavelength(-1.0, 5.0)
    with pytest.raises(ValueError, match="frequency"):
        wavelength(10.0, 0.0)


@pytest.mark.parametrize("speed_kmh", [40.0, 70.0])
def test_order_spectrum_line_at_inverse_circumference(speed_kmh):
    v = speed_kmh / 3.6
    x = sine(v / CIRCUMFERENCE, duration_s=30.0, fs=200.0)
    n, a = order_spectrum(x, 200.0, v)
    peak_n, peak_a = dominant_peak(n, a)
    assert peak_n == pytest.approx(1 / CIRCUMFERENCE, rel=2e-3)
    assert peak_a == pytest.approx(1.0, rel=0.04)
    assert n[1] == pytest.approx(1 / (v * 30.0), rel=1e-3)  # line spacing 1/distance


def test_order_spectrum_sharpens_a_run_up():
    fs, duration = 200.0, 40.0
    t = np.arange(int(duration * fs)) / fs
    v = 8.0 + 0.25 * t  # 8 -> 18 m/s
    distance = 8.0 * t + 0.125 * t**2
    x = np.sin(2 * np.pi * distance / CIRCUMFERENCE)
    n, a = order_spectrum(x, fs, v)
    peak_n, peak_a = dominant_peak(n, a)
    assert peak_n == pytest.approx(1 / CIRCUMFERENCE, rel=2e-3)
    assert peak_a > 0.8
    # in time the same signal smears over 2.7 ... 6.1 Hz
    f, a_time = amplitude_spectrum(x, fs, window="hann")
    assert a_time.max() < 0.4


def test_order_spectrum_rejects_bad_speed():
    with pytest.raises(ValueError, match="speed"):
        order_spectrum(np.ones(100), FS, 0.0)
    with pytest.raises(ValueError, match="samples"):
        order_spectrum(np.ones(100), FS, np.ones(50))
    with pytest.raises(ValueError, match="speed"):
        order_spectrum(np.ones(100), FS, -np.ones(100))


# ---- plots --------------------------------------------------------------------------
def test_spectrum_plots_return_labelled_figures():
    f, a = amplitude_spectrum(sine(2.0), FS)
    fig = plot_amplitude_spectrum(f, a, label="run")
    assert isinstance(fig, Figure)
    ax = fig.axes[0]
    np.testing.assert_array_equal(ax.lines[0].get_ydata(), a)
    assert "Hz" in ax.get_xlabel() and "m/s" in ax.get_ylabel()

    fig = plot_psd(*welch_psd(sine(2.0, 20.0), FS))
    assert fig.axes[0].get_yscale() == "log"

    t, fr, s = stft(sine(2.0, 20.0), FS)
    fig = plot_stft(t, fr, s, fmax=10.0)
    assert len(fig.axes) == 2  # map and colour bar
    assert "s" in fig.axes[0].get_xlabel() and "Hz" in fig.axes[0].get_ylabel()
    assert fig.axes[0].get_ylim()[1] == pytest.approx(10.0)
    with pytest.raises(ValueError, match="shape"):
        plot_stft(t, fr, s.T)


def test_plot_into_given_axes():
    fig = Figure()
    ax = fig.add_subplot()
    f, a = amplitude_spectrum(sine(2.0), FS)
    assert plot_amplitude_spectrum(f, a, ax=ax) is fig
    assert plot_psd(f, a + 1e-12, ax=ax, color="r") is fig
    assert len(ax.lines) == 2
