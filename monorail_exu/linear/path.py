"""The fast frequency-domain path: the linearized vehicle under the track spectrum
and the wheel out-of-round lines.

One linearization about static equilibrium per (case, speed),
``M q'' + C q' + K q = B u + Bd u'``, decomposed once into the complex modes of its
first-order form (:class:`monorail_exu.linear.system.LinearSystem`); every frequency
after that costs a few small matrix products. From it:

* the acceleration PSD of every sensor channel under the track irregularities
  (FRA spectra of :mod:`monorail_exu.inputs.fra_spectra`, band-limited and scaled like the
  time-domain profiles of :func:`monorail_exu.model.from_case.track_surfaces_for`);
* the complex amplitude of every deterministic line (wheel out-of-round
  harmonics, test-rig shaker sines);
* the metrics of :func:`monorail_exu.simulation.metrics.flat_metrics` (RMS, line amplitude
  at v / C, expected GB 5599 Sperling index) without a time integration:
  :func:`linear_run_metrics`.

Conventions. Complex amplitudes use ``x(t) = Re(X exp(i omega t))``; a sensor's
acceleration per unit input is ``H = -omega^2 R (-omega^2 M + i omega C + K)^-1
(B + i omega Bd)`` with ``R`` its displacement row
(:func:`monorail_exu.model.linearize.sensor_matrix`). PSDs are one-sided, ``variance =
integral of S df``.

Sources. Random response of a linear system ``S_y = |H|^2 S_u`` and the
space-to-time conversion ``S_t(f) = S(Omega) 2 pi / v`` at ``Omega = 2 pi f / v``:
D. E. Newland, *An Introduction to Random Vibrations, Spectral and Wavelet
Analysis*, 3rd ed., Longman 1993 (transmission of random vibration, several
correlated inputs). FRA spectra: ``docs/references.md`` §3. Sperling index
(GB 5599-85 / GB/T 5599-2019): ``docs/references.md`` §1. Expected periodogram
(spectrum convolved with Fejer's kernel): D. B. Percival and A. T. Walden,
*Spectral Analysis for Physical Applications*, Cambridge 1993, ch. 6. The expected
index from the line statistics: :mod:`monorail_exu.analysis.sperling_expectation`.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from monorail_exu.analysis.sperling import near_lines
from monorail_exu.analysis.sperling_expectation import sperling_expectation, sperling_expected_share
from monorail_exu.config.case import Case
from monorail_exu.inputs.fra_spectra import fra_psd
from monorail_exu.inputs.wheels import tyre_group
from monorail_exu.linear.system import LinearSystem
from monorail_exu.simulation.metrics import (
    LINE_SHARE_HALF_WIDTH_HZ,
    STUDY_CHANNELS,
    oor_frequency_hz,
    oor_line_frequencies_hz,
)

__all__ = [
    "LinearResponse",
    "TrackProfile",
    "temporal_track_psd",
    "track_profiles",
    "SPERLING_BAND_HZ",
    "SPERLING_SEGMENT_S",
    "linear_response",
    "linear_run_metrics",
    "track_response_psd",
    "transfer_function",
]

#: Segment length of the Sperling index, s (GB/T 5599-2019; as in ``flat_metrics``).
SPERLING_SEGMENT_S = 5.0

#: Band of the RMS and of the Sperling index, Hz (the upper limit is capped at fs / 2).
SPERLING_BAND_HZ = (0.5, 40.0)

#: Frequency grid points per Sperling line spacing 1 / T (grid step 1 / (4 T) = 0.05 Hz).
#: For the study vehicle at 20-70 km/h RMS and E[W] are within 0.05 % of a 4 times finer grid.
GRID_OVERSAMPLING = 4


# --------------------------------------------------------------------------------------
# results
# --------------------------------------------------------------------------------------
@dataclass
class LinearResponse:
    """Frequency-domain response of one case at one speed (for plotting).

    Attributes
    ----------
    frequency_hz : ndarray, shape (n_f,)
        Frequencies of ``psd``, Hz.
    psd : dict of str to ndarray
        One-sided acceleration PSD of the random (track) part per channel
        (``carbody_front_z``, ...), (m/s^2)^2/Hz; zero outside the track band.
    lines : list of (float, dict of str to complex)
        Deterministic lines (wheel out-of-round harmonics, shaker sines): their
        frequency in Hz and per channel the complex acceleration amplitude in m/s^2,
        ``a(t) = Re(A exp(2 pi i f t))``, lowest frequency first.
    speed_kmh : float
        Running speed, km/h.
    rolling_circumference_m : float
        Mean of 2 pi times the driving tyres' loaded radius, m.
    """

    frequency_hz: np.ndarray
    psd: dict
    lines: list
    speed_kmh: float
    rolling_circumference_m: float


@dataclass
class TrackProfile:
    """One independent track irregularity and how it enters every tyre."""

    name: str
    kind: str            # spectrum of track.fra_psd
    gains: np.ndarray    # (n_tyres,), surface displacement per m of the profile


@dataclass
class _Line:
    """One deterministic line: its frequency and complex input under every tyre."""

    frequency_hz: float
    weights: np.ndarray          # (n_tyres,) complex input amplitude, m
    radius: bool = False         # the weights are radius deviations (method 2), not surface inputs


# --------------------------------------------------------------------------------------
# the excitation of a case
# --------------------------------------------------------------------------------------
def track_profiles(case: Case, surfaces: list[str]) -> list[TrackProfile]:
    """Independent irregularity profiles of the case's track and their tyre gains.

    Mirrors :func:`monorail_exu.inputs.track.build_track_surfaces`: one vertical profile on
    both running surfaces, the cross level as +-c/2, the alignment as +1 on the left and
    -1 on the right guide surfaces (upper and lower), per level a width variation as
    +w/2 on both sides of that level.
    """
    tr = case.track
    if tr.shaker is not None or (tr.scale == 0 and tr.profile_csv is None):
        return []
    if tr.profile_csv is not None:
        raise ValueError(f"{case.source}: track.profile_csv: the linear path needs a spectrum; "
                         "a measured profile is not supported (use monorail_exu.simulation.run.simulate_run)")
    s = np.array(surfaces)
    out = []
    if tr.vertical:
        out.append(TrackProfile("vertical", "vertical", np.char.startswith(s, "running_").astype(float)))
    if tr.cross_level:
        out.append(TrackProfile("cross_level", "cross_level",
                            0.5 * (s == "running_left") - 0.5 * (s == "running_right")))
    if tr.alignment:
        left = np.char.startswith(s, "guide_") & np.char.endswith(s, "_left")
        right = np.char.startswith(s, "guide_") & np.char.endswith(s, "_right")
        out.append(TrackProfile("alignment", "alignment", left * 1.0 - right * 1.0))
    if tr.width_variation:
        for level in ("upper", "lower"):
            out.append(TrackProfile(f"width_{level}", "alignment", 0.5 * np.char.startswith(s, f"guide_{level}_")))
    return out


def temporal_track_psd(case: Case, kind: str, speed: float, frequency_hz: np.ndarray) -> np.ndarray:
    """One-sided temporal PSD of a profile seen at speed v, m^2/Hz.

    ``S_t(f) = scale^2 S(Omega) 2 pi / v`` at ``Omega = 2 pi f / v`` for wavelengths
    strictly inside ``track.wavelength_band_m``, zero elsewhere (as the generated
    profiles of :func:`monorail_exu.inputs.random_profile.generate_profile`).
    """
    tr = case.track
    lam_min, lam_max = tr.wavelength_band_m
    f = np.asarray(frequency_hz, dtype=float)
    inside = (f > speed / lam_max) & (f < speed / lam_min)
    out = np.zeros_like(f)
    om = 2 * np.pi * f[inside] / speed
    out[inside] = tr.scale ** 2 * fra_psd(om, kind, tr.track_class) * 2 * np.pi / speed
    return out


def _track_band_hz(case: Case, speed: float) -> tuple[float, float]:
    lam_min, lam_max = case.track.wavelength_band_m
    return speed / lam_max, speed / lam_min


def _deterministic_lines(case: Case, system: LinearSystem) -> list[_Line]:
    """Wheel out-of-round harmonics and shaker sines as lines (same frequency: one line).

    Out-of-round (either method): under driving tyre j ``u_j = e cos(2 pi n v t / C_j +
    phi_j)``, i.e. the complex input ``e exp(i phi_j)`` at ``f = n v / C_j``; phi_j is the
    tyre's phase from :func:`~monorail_exu.inputs.wheels.resolve_harmonics` (for
    ``track_fixed`` it carries the tyre's track position, 2 pi n x_j / C_j). Method 1 is a
    surface input; method 2 (``radius_deviation``) a radius deviation, which deflects the
    tyre alike but also lengthens its hub-to-contact distance (the wheel's
    once-per-revolution tangential speed variation): it uses the radius-input matrices.
    Shaker: ``A sin(2 pi f t)`` under every driving tyre, the complex input ``-i A``.
    """
    n_t = len(system.tyre_names)
    v = system.speed
    radius = case.wheels.method == "radius_deviation"
    raw = []
    for h in system.harmonics():
        w = np.zeros(n_t, dtype=complex)
        w[int(system.driving[h.tyre])] = h.amplitude * np.exp(1j * h.phase)
        raw.append(_Line(float(h.order * v / system.rolling_circumference[h.tyre]), w, radius))
    shaker = case.track.shaker
    if shaker is not None:
        for f in shaker.frequencies_hz:
            w = np.zeros(n_t, dtype=complex)
            w[system.driving] = -1j * shaker.amplitude_mm * 1e-3
            raw.append(_Line(float(f), w))
    # one line per frequency (amplitudes at one frequency add coherently)
    merged: list[_Line] = []
    for line in sorted(raw, key=lambda x: x.frequency_hz):
        if (merged and merged[-1].radius == line.radius
                and abs(merged[-1].frequency_hz - line.frequency_hz) <= 1e-9 * abs(line.frequency_hz)):
            merged[-1].weights = merged[-1].weights + line.weights
        else:
            merged.append(line)
    return merged


def _line_amplitudes(system: LinearSystem, lines: list[_Line]) -> np.ndarray:
    """Complex acceleration amplitude of every line, m/s^2, shape (n_ch, n_lines)."""
    if not lines:
        return np.zeros((len(system.channels), 0), dtype=complex)
    out = np.zeros((len(system.channels), len(lines)), dtype=complex)
    for radius in (False, True):
        k = np.array([i for i, ln in enumerate(lines) if ln.radius == radius], dtype=int)
        if k.size:
            f = np.array([lines[i].frequency_hz for i in k])
            gains = np.stack([lines[i].weights for i in k], axis=1)
            y = system.pattern_transfer(f, gains, radius=radius)     # every line at every frequency
            out[:, k] = y[np.arange(k.size), :, np.arange(k.size)].T
    return out


def _random_psd(system: LinearSystem, profiles: list[TrackProfile], frequency_hz: np.ndarray) -> np.ndarray:
    """One-sided acceleration PSD per channel under the track profiles, (n_ch, n_f).

    ``S_y(f) = sum_p |sum_i H_yi(omega) g_ip exp(i omega a_i / v)|^2 S_p,t(f)``: tyre i at
    longitudinal position a_i sees profile p delayed by a_i / v (ahead of the car centre
    for a_i > 0) with gain g_ip.
    """
    f = np.asarray(frequency_hz, dtype=float)
    out = np.zeros((len(system.channels), f.size))
    if not profiles or f.size == 0:
        return out
    v = system.speed
    gains = np.stack([p.gains for p in profiles], axis=1)                     # (n_t, n_p)
    H = system.pattern_transfer(f, gains, delayed=True)                       # (n_f, n_ch, n_p)
    for k, p in enumerate(profiles):
        out += (np.abs(H[:, :, k]) ** 2).T * temporal_track_psd(system.case, p.kind, v, f)[None, :]
    return out


def track_response_psd(system: LinearSystem, frequency_hz) -> np.ndarray:
    """One-sided acceleration PSD per channel under the case's track irregularity.

    Parameters
    ----------
    system : LinearSystem
    frequency_hz : array_like, shape (n_f,)
        Hz (> 0).

    Returns
    -------
    ndarray, shape (n_ch, n_f)
        (m/s^2)^2/Hz; zero without a track spectrum.
    """
    return _random_psd(system, track_profiles(system.case, system.surfaces), frequency_hz)


# --------------------------------------------------------------------------------------
# Sperling index: the per-line statistics of the GB 5599 spectral estimator
# --------------------------------------------------------------------------------------
def _fejer(delta_bins, n: int) -> np.ndarray:
    """|D|^2 of the normalized rectangular-window (Dirichlet) kernel of n samples.

    ``D(delta) = sin(pi delta) / (n sin(pi delta / n))`` with ``delta`` the frequency
    offset in DFT bins; 1 at delta = 0 (mod n).
    """
    d = np.asarray(delta_bins, dtype=float)
    den = n * np.sin(np.pi * d / n)
    num = np.sin(np.pi * d)
    small = np.abs(den) < 1e-12
    out = np.where(small, 1.0, num / np.where(small, 1.0, den))
    return out * out


@dataclass
class _Grid:
    """Quadrature of the random part on the grid ``f_l = l df``, ``df = 1 / (m T)``.

    The cells ``[f_l - df/2, f_l + df/2]`` are cut at the track band's edges and at the
    metric band's edges (0.5 Hz, min(40 Hz, fs / 2)); every piece is evaluated at its
    midpoint (midpoint rule, second order also at the band edges) and placed at its
    cell's index l for the convolution with Fejer's kernel.
    """

    n_seg: int            # samples per Sperling segment
    m: int                # oversampling
    df: float             # Hz
    index: np.ndarray     # l of each piece
    f: np.ndarray         # midpoint of each piece, Hz
    weight: np.ndarray    # length of each piece, Hz
    in_band: np.ndarray   # piece inside the metric band (RMS)


def _grid(fs: float, f_lo: float, f_hi: float, m: int = GRID_OVERSAMPLING) -> _Grid:
    n_seg = int(round(SPERLING_SEGMENT_S * fs))
    df = fs / (m * n_seg)
    f_hi = min(f_hi, fs / 2)
    if not f_hi > f_lo:
        empty = np.zeros(0)
        return _Grid(n_seg, m, df, np.zeros(0, int), empty, empty, np.zeros(0, bool))
    fmin, fmax = SPERLING_BAND_HZ[0], min(SPERLING_BAND_HZ[1], fs / 2)
    edges = (np.arange(np.floor(f_lo / df + 0.5), np.ceil(f_hi / df - 0.5) + 1) + 0.5) * df
    cuts = [x for x in (fmin, fmax) if f_lo < x < f_hi]
    edges = np.unique(np.concatenate(([f_lo, f_hi], cuts, edges[(edges > f_lo) & (edges < f_hi)])))
    mid = 0.5 * (edges[:-1] + edges[1:])
    index = np.floor(mid / df + 0.5).astype(int)
    return _Grid(n_seg, m, df, index, mid, np.diff(edges), (mid >= fmin) & (mid <= fmax))


def _sperling_lines(fs: float, n_seg: int) -> tuple[np.ndarray, np.ndarray]:
    """DFT lines k and frequencies f_k = k fs / N evaluated by ``flat_metrics``'s Sperling."""
    fmin, fmax = SPERLING_BAND_HZ[0], min(SPERLING_BAND_HZ[1], fs / 2)
    k = np.arange(1, n_seg // 2 + 1)
    f = np.fft.rfftfreq(n_seg, 1.0 / fs)[1:]
    keep = (f >= fmin) & (f <= fmax)
    return k[keep], f[keep]


def _random_line_ms(grid: _Grid, psd: np.ndarray, k: np.ndarray) -> np.ndarray:
    """E[A_k^2] of the random part in the lines k of an N-sample rectangular window.

    ``E[A_k^2] = 2 integral S(f) (|D(f - f_k)|^2 + |D(f + f_k)|^2) df`` (the expected
    periodogram: the PSD convolved with Fejer's kernel, Percival & Walden ch. 6),
    as a circular convolution on the grid by FFT; ``2 S(f_k) / T`` for a smooth S.

    Parameters
    ----------
    psd : ndarray, shape (n_ch, n_grid)
        One-sided PSD on ``grid.f``, (m/s^2)^2/Hz.
    """
    n_ch = psd.shape[0]
    if grid.f.size == 0:
        return np.zeros((n_ch, k.size))
    size = grid.m * grid.n_seg
    half = 0.5 * psd * grid.weight[None, :]
    # every piece at +f_l and at -f_l (mod size), summed per grid point (pieces of cut cells share one)
    cols = np.concatenate((grid.index % size, (-grid.index) % size))
    flat = (np.arange(n_ch)[:, None] * size + cols[None, :]).ravel()
    two_sided = np.bincount(flat, weights=np.concatenate((half, half), axis=1).ravel(),
                            minlength=n_ch * size).reshape(n_ch, size)
    conv = np.fft.irfft(np.fft.rfft(two_sided, axis=1) * _fejer_spectrum(grid.m, grid.n_seg)[None, :], n=size, axis=1)
    return 4.0 * np.maximum(conv[:, k * grid.m], 0.0)


@lru_cache(maxsize=8)
def _fejer_spectrum(m: int, n_seg: int) -> np.ndarray:
    """rfft of Fejer's kernel on the grid of ``m n_seg`` points (``m`` per DFT bin), read-only."""
    out = np.fft.rfft(_fejer(np.arange(m * n_seg) / m, n_seg))
    out.flags.writeable = False
    return out


def _deterministic_line_amplitude(lines_f: np.ndarray, amplitudes: np.ndarray, f_k: np.ndarray,
                                  n_seg: int, fs: float) -> np.ndarray:
    """nu_k per channel: the deterministic lines' peak amplitude in every DFT line.

    A sine of amplitude a at f0 shows ``a |D(f_k - f0)|`` in line k (rectangular window,
    D the Dirichlet kernel); its negative-frequency image ``a |D(f_k + f0)|`` and other
    lines are added in power (their relative phase changes from segment to segment).

    Parameters
    ----------
    lines_f : ndarray, shape (n_lines,)
    amplitudes : ndarray, shape (n_ch, n_lines)
        |complex amplitude|, m/s^2.
    """
    if lines_f.size == 0:
        return np.zeros((amplitudes.shape[0], f_k.size))
    T = n_seg / fs
    kern = (_fejer((f_k[:, None] - lines_f[None, :]) * T, n_seg)
            + _fejer((f_k[:, None] + lines_f[None, :]) * T, n_seg))      # (n_k, n_lines)
    return np.sqrt((amplitudes ** 2) @ kern.T)


# --------------------------------------------------------------------------------------
# public API
# --------------------------------------------------------------------------------------
def _study_channels(case: Case) -> list[str]:
    sensors = case.vehicle.sensors
    return [ch for ch in STUDY_CHANNELS if ch.rpartition("_")[0] in sensors]


def linear_run_metrics(case: Case, speed_kmh: float, line_share: bool = False) -> dict:
    """The metrics of :func:`monorail_exu.simulation.metrics.flat_metrics` from the linear model.

    Parameters
    ----------
    case : Case
        Track spectrum, wheel out-of-round (or shaker) and vehicle; the output rate
        ``run.sample_rate_hz`` sets the Sperling band's upper limit (min(40, fs / 2)).
    speed_kmh : float
        Running speed, km/h.
    line_share : bool
        Also return ``<ch>.sperling_line_share`` of every car-body vertical channel.

    Returns
    -------
    dict
        Exactly the keys of ``flat_metrics`` (with ``line_share`` followed by the shares):
        ``rolling_circumference_m`` (m), ``oor_frequency_hz`` (v / C, Hz), and per channel of
        :data:`~monorail_exu.simulation.metrics.STUDY_CHANNELS` the vehicle has:

        * ``<ch>.rms``: ``sqrt(integral of S over 0.5-40 Hz + sum of a^2/2 of the lines
          in that band)``, m/s^2;
        * ``<ch>.oor_amplitude``: peak amplitude of the line at v / C (order 1), m/s^2
          (0 without out-of-round);
        * ``<ch>.sperling`` (car-body channels; vertical for ``_z``, lateral for
          ``_y``): E[W] of the GB 5599 spectral estimator with 5 s rectangular
          segments, lines f_k = k / T in 0.5-40 Hz (see :func:`~.sperling_expectation`;
          random part per line from the expected periodogram, the deterministic lines
          through the Dirichlet kernel).
        * ``<ch>.sperling_line_share`` (``line_share``; car-body ``_z`` channels): the
          expected share ``E[S_near] / E[S]`` of the Sperling sum in the lines within
          0.3 Hz of ``n v / C``, n = 1, 2, 3
          (:func:`~monorail_exu.analysis.sperling_expectation.sperling_expected_share`),
          what the time domain's pooled share estimates.

        The running-safety indicators of the time domain (tyre load ratios, load
        transfer, side-tyre force ranges, time without load) are not computed here: they
        are extremes and percentiles of nonlinear (unilateral) contact forces.

    Notes
    -----
    One linearization; the random part is evaluated on a 1 / (4 T) = 0.05 Hz grid over
    the track band. Assumes the linear regime (no tyre lift-off). The time-domain mean of
    W over segments (and seeds) estimates E[W]; W of the expected spectrum would be 1-2 %
    higher for a purely random response (``statistic="of_mean"`` of
    :func:`~.sperling_expectation`). Checked against :func:`monorail_exu.simulation.run.simulate_run`
    in ``tests/integration/test_frequency.py``.
    """
    channels = _study_channels(case)
    system = LinearSystem(case, speed_kmh, channels)
    return _metrics(case, system, line_share)


def _metrics(case: Case, system: LinearSystem, line_share: bool = False) -> dict:
    v = system.speed
    fs = float(case.run.sample_rate_hz)
    circumference = system.rolling_circumference_m()
    f_oor = oor_frequency_hz(system.speed_kmh, circumference)
    fmin, fmax = SPERLING_BAND_HZ[0], min(SPERLING_BAND_HZ[1], fs / 2)

    profiles = track_profiles(case, system.surfaces)
    f_lo, f_hi = _track_band_hz(case, v)
    grid = _grid(fs, f_lo, f_hi) if profiles else _grid(fs, 1.0, 0.0)
    psd = _random_psd(system, profiles, grid.f)                         # (n_ch, n_grid)
    mean_square = psd @ (grid.weight * grid.in_band)

    lines = _deterministic_lines(case, system)
    A = _line_amplitudes(system, lines)                                  # (n_ch, n_lines)
    lines_f = np.array([ln.frequency_hz for ln in lines])
    in_band = (lines_f >= fmin) & (lines_f <= fmax)
    mean_square = mean_square + 0.5 * np.sum(np.abs(A[:, in_band]) ** 2, axis=1)
    at_oor = np.isclose(lines_f, f_oor, rtol=1e-9, atol=0.0)
    oor = np.abs(A[:, at_oor].sum(axis=1))

    k, f_k = _sperling_lines(fs, grid.n_seg)
    ms_k = _random_line_ms(grid, psd, k)
    nu_k = _deterministic_line_amplitude(lines_f, np.abs(A), f_k, grid.n_seg, fs)

    row = {"rolling_circumference_m": circumference, "oor_frequency_hz": f_oor}
    for c, name in enumerate(system.channels):
        row[f"{name}.rms"] = float(np.sqrt(mean_square[c]))
        row[f"{name}.oor_amplitude"] = float(oor[c])
        if name.startswith("carbody_"):
            direction = "vertical" if name.endswith("_z") else "lateral"
            row[f"{name}.sperling"] = sperling_expectation(f_k, ms_k[c], nu_k[c], direction)
    if line_share:
        near = near_lines(f_k, oor_line_frequencies_hz(system.speed_kmh, circumference), LINE_SHARE_HALF_WIDTH_HZ)
        for c, name in enumerate(system.channels):
            if name.startswith("carbody_") and name.endswith("_z"):
                row[f"{name}.sperling_line_share"] = sperling_expected_share(f_k, ms_k[c], nu_k[c], near)
    return row


def linear_response(case: Case, speed_kmh: float, frequency_hz=None) -> LinearResponse:
    """PSD of the random part and the deterministic lines of every sensor channel.

    Parameters
    ----------
    case : Case
    speed_kmh : float
        km/h.
    frequency_hz : array_like, optional
        Frequencies of the PSD, Hz (> 0); default 0.1-50 Hz in steps of 0.025 Hz.

    Returns
    -------
    LinearResponse
        ``psd`` per channel ``<sensor>_<x|y|z>`` in (m/s^2)^2/Hz (the track part,
        ``S_y = sum_p |H_y,p|^2 S_p,t``), ``lines`` with the complex amplitudes in m/s^2.
    """
    f = np.arange(0.1, 50.0 + 1e-9, 0.025) if frequency_hz is None else np.asarray(frequency_hz, dtype=float)
    if f.ndim != 1 or np.any(f <= 0) or not np.all(np.isfinite(f)):
        raise ValueError("frequency_hz must be a 1-D array of finite frequencies > 0 Hz")
    system = LinearSystem(case, speed_kmh)
    profiles = track_profiles(case, system.surfaces)
    psd = _random_psd(system, profiles, f)
    lines = _deterministic_lines(case, system)
    A = _line_amplitudes(system, lines)
    out_lines = [(ln.frequency_hz, {ch: complex(A[c, j]) for c, ch in enumerate(system.channels)})
                 for j, ln in enumerate(lines)]
    return LinearResponse(f, {ch: psd[c] for c, ch in enumerate(system.channels)}, out_lines,
                          system.speed_kmh, system.rolling_circumference_m())


def _select_tyres(names: list[str], kinds, tyres) -> np.ndarray:
    """Indices of the tyres a selection names (see :func:`transfer_function`)."""
    items = [tyres] if isinstance(tyres, str) else list(tyres)
    driving = [n for n, k in zip(names, kinds) if k == "driving"]
    out: set[int] = set()
    for item in items:
        if item == "driving":
            out |= {i for i, k in enumerate(kinds) if k == "driving"}
        elif item == "all":
            out |= set(range(len(names)))
        elif item in names:
            out.add(names.index(item))
        else:
            try:
                group = tyre_group(item, driving)
            except ValueError:
                group = []
            if not group:
                raise ValueError(f"unknown tyre selection '{item}': use driving, all, bogie_<front|rear>, "
                                 "axle_<front|rear>_<1|2> or tyre names")
            out |= {names.index(driving[j]) for j in group}
    return np.array(sorted(out), dtype=int)


def transfer_function(case: Case, speed_kmh: float, frequency_hz, channel: str, tyres="driving") -> np.ndarray:
    """Acceleration of a channel per m of in-phase surface input under selected tyres.

    Parameters
    ----------
    case : Case
        Only its vehicle is used.
    speed_kmh : float
        km/h (the tyre slip damping C_alpha / v depends on it).
    frequency_hz : float or array_like
        Hz (> 0).
    channel : str
        ``<sensor>_<x|y|z>``, e.g. ``carbody_front_z``.
    tyres : str or list of str
        ``driving`` (default), ``all``, a group of :func:`monorail_exu.inputs.wheels.tyre_group`
        (``bogie_front``, ``axle_rear_1``, ...) or tyre names of
        :func:`monorail_exu.model.layout.tyre_layout`; the same input ``u(t)`` along each
        selected tyre's outward normal, no time delay.

    Returns
    -------
    ndarray of complex, shape of ``frequency_hz``
        ``H(f) = -omega^2 R (-omega^2 M + i omega C + K)^-1 (B + i omega Bd) s`` with s
        the selection vector, (m/s^2)/m.
    """
    f = np.asarray(frequency_hz, dtype=float)
    if np.any(f <= 0) or not np.all(np.isfinite(f)):
        raise ValueError("frequency_hz must be finite and > 0 Hz")
    system = LinearSystem(case, speed_kmh, [channel])
    sel = _select_tyres(system.tyre_names, system.kinds, tyres)
    w = np.zeros((len(system.tyre_names), 1))
    w[sel, 0] = 1.0
    H = system.pattern_transfer(f.ravel(), w)[:, 0, 0]
    return H.reshape(f.shape)
