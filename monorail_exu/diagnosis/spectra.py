"""Model spectra on the Welch grid of a measured record.

The diagnosis compares a measured Welch PSD (Hann window, 4 s segments, 50 % overlap,
one-sided, (m/s^2)^2/Hz) with the PSD the linearized vehicle model predicts for the
same estimator. Three kinds of content enter a model spectrum:

* the random response to the track irregularity, ``S_c(f) = sum_p |sum_i H_ci(f) g_ip
  exp(i omega a_i / v)|^2 S_p,t(f)`` (Newland, *An Introduction to Random Vibrations*,
  3rd ed., ch. 7 and 16), smeared exactly by the Hann window's spectral kernel: the
  expected Welch estimate is ``E[P(f)] = integral of S(nu) (K(f - nu) + K(f + nu)) dnu``
  (Percival and Walden, *Spectral Analysis for Physical Applications*, section 6.3);
* deterministic lines ``a cos(2 pi f0 t + phi)``: ``a^2 / 2 (K(f - f0) + K(f + f0))``;
* a white sensor-noise floor per channel.

``K(delta) = |W(delta)|^2 / (fs sum w_n^2)`` with ``W`` the DTFT of the periodic Hann
window of ``nperseg`` samples; it integrates to 1 over frequency.

The linear model is :func:`monorail_exu.model.linearize.linearize` of
:func:`monorail_exu.linear.modes.static_model` with the surface-input matrices of
:func:`monorail_exu.model.linearize.input_matrices` and the sensor rows of
:func:`monorail_exu.model.linearize.sensor_matrix`.
"""
from __future__ import annotations

import logging
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from monorail_exu.analysis.spectra import welch_psd, welch_segment_count
from monorail_exu.config.case import Case
from monorail_exu.linear.modes import static_model
from monorail_exu.linear.path import temporal_track_psd, track_profiles
from monorail_exu.model.linearize import channel_matrix, input_matrices, linearize

log = logging.getLogger(__name__)

#: Welch segment length, s, and overlap fraction of the diagnosis.
SEGMENT_S = 4.0
OVERLAP = 0.5
#: Band of the gap metric, Hz.
BAND_HZ = (0.5, 20.0)
#: Fine-grid points per Welch bin for the kernel quadrature of the random part.
OVERSAMPLING = 8
#: Half-width of the smearing kernel, Hz (Hann side lobes below -90 dB beyond it).
KERNEL_HALF_WIDTH_HZ = 4.0


#: Largest m n k of one matrix product: OpenBLAS runs zgemm single-threaded below 2^16;
#: threaded products of small matrices are very slow on a loaded machine (threads wait
#: for busy cores), so frequency sweeps are cut into blocks that stay below it.
_MAX_MNK = 65536


# --------------------------------------------------------------------------------------
# the Welch grid and the Hann kernel
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class WelchGrid:
    """Segmentation and frequencies of the Welch estimate of one record.

    Attributes
    ----------
    fs : float
        Sampling rate, Hz.
    n_samples : int
        Samples of the record.
    nperseg, noverlap : int
        Segment length and overlap, samples.
    n_segments : int
        Number K of averaged segments.
    frequency_hz : ndarray
        Every one-sided Welch frequency ``k fs / nperseg``, Hz.
    """

    fs: float
    n_samples: int
    nperseg: int
    noverlap: int
    n_segments: int
    frequency_hz: np.ndarray = field(repr=False)

    @property
    def df(self) -> float:
        """Bin spacing, Hz."""
        return self.fs / self.nperseg

    @property
    def band(self) -> np.ndarray:
        """Boolean mask of the bins inside :data:`BAND_HZ` (inclusive)."""
        f = self.frequency_hz
        return (f >= BAND_HZ[0] - 1e-9) & (f <= BAND_HZ[1] + 1e-9)

    @property
    def band_hz(self) -> np.ndarray:
        """Frequencies of the band bins, Hz."""
        return self.frequency_hz[self.band]

    @property
    def noise_band(self) -> np.ndarray:
        """Mask of the bins used for the noise floor: 20 Hz to 0.8 Nyquist."""
        f = self.frequency_hz
        return (f > BAND_HZ[1] + 1e-9) & (f <= 0.8 * self.fs / 2)


def welch_grid(fs: float, n_samples: int) -> WelchGrid:
    """The :class:`WelchGrid` of a record of ``n_samples`` at ``fs`` (4 s, 50 %)."""
    nperseg = int(round(SEGMENT_S * fs))
    noverlap = min(int(round(OVERLAP * nperseg)), nperseg - 1)
    k = welch_segment_count(int(n_samples), fs, SEGMENT_S, OVERLAP)
    return WelchGrid(float(fs), int(n_samples), nperseg, noverlap, k,
                     np.fft.rfftfreq(nperseg, 1.0 / fs))


def measured_psd(x: np.ndarray, fs: float) -> np.ndarray:
    """One-sided Welch PSD of a record, (unit of x)^2/Hz, on its :class:`WelchGrid`."""
    return welch_psd(np.asarray(x, dtype=float), fs, SEGMENT_S, OVERLAP).values


def hann_kernel(offset_hz, fs: float, nperseg: int) -> np.ndarray:
    """Spectral kernel of the one-sided Welch estimate with a periodic Hann window.

    Parameters
    ----------
    offset_hz : array_like
        Frequency offset from the bin, Hz.
    fs : float
        Sampling rate, Hz.
    nperseg : int
        Segment length, samples.

    Returns
    -------
    ndarray
        ``K(delta) = |W(delta)|^2 / (fs sum w^2)``, 1/Hz: a sine of amplitude ``a`` at
        ``f0`` adds ``a^2 / 2 K(f - f0)`` to the one-sided PSD at ``f`` (its image
        ``K(f + f0)`` aside). ``integral K = 1``.

    Notes
    -----
    ``w_n = 1/2 - 1/4 e^{i alpha n} - 1/4 e^{-i alpha n}``, ``alpha = 2 pi / N``, so with
    the Dirichlet kernel ``D(theta) = sin(N theta / 2) / sin(theta / 2)``::

        |W(theta)|^2 = (D0 / 2 + cos(pi / N) (D- + D+) / 4)^2 + (sin(pi / N) (D+ - D-) / 4)^2

    ``D0 = D(theta)``, ``D-+ = D(theta -+ alpha)``; ``sum w^2 = 3 N / 8``.
    """
    d = np.asarray(offset_hz, dtype=float)
    n = int(nperseg)
    theta = 2 * np.pi * d / fs
    alpha = 2 * np.pi / n
    s = np.sin(0.5 * n * theta)

    def dirichlet(t, sign):
        den = np.sin(0.5 * t)
        small = np.abs(den) < 1e-12
        # at t = 2 pi m the limit is N (-1)^(m (N - 1)); the numerator sin(N t / 2) = sign * s
        limit = n * np.cos(0.5 * t * (n - 1))
        return np.where(small, limit, sign * s / np.where(small, 1.0, den))

    d0 = dirichlet(theta, 1.0)
    dm = dirichlet(theta - alpha, -1.0)
    dp = dirichlet(theta + alpha, -1.0)
    c, sn = np.cos(np.pi / n), np.sin(np.pi / n)
    W2 = (0.5 * d0 + 0.25 * c * (dm + dp)) ** 2 + (0.25 * sn * (dp - dm)) ** 2
    return W2 / (fs * 0.375 * n)


def quadrature(grid: WelchGrid, f_max: float, cuts=()) -> tuple[np.ndarray, np.ndarray]:
    """Midpoint quadrature of a PSD on cells of ``df / OVERSAMPLING`` up to ``f_max``.

    Cells are cut at ``cuts`` (the track band's edges, where the spectrum jumps), so the
    content next to an edge sits at the right frequency (the Hann kernel is steep near
    its first zeros, and the edge is where the track response is largest).

    Returns
    -------
    frequency_hz, weight_hz : ndarray
        Midpoint and length of every piece, Hz.
    """
    h = grid.df / OVERSAMPLING
    n = int(np.ceil(f_max / h))
    edges = np.arange(n + 1) * h
    extra = [c for c in cuts if 0 < c < edges[-1]]
    if extra:
        edges = np.unique(np.concatenate([edges, extra]))
    return 0.5 * (edges[:-1] + edges[1:]), np.diff(edges)


def fine_grid(grid: WelchGrid, f_max: float) -> np.ndarray:
    """Cell midpoints of the quadrature grid (spacing df / OVERSAMPLING) up to ``f_max``."""
    return quadrature(grid, f_max)[0]


def smear_matrix(bins_hz: np.ndarray, fine_hz: np.ndarray, grid: WelchGrid, weight_hz=None) -> np.ndarray:
    """Matrix turning a one-sided PSD on ``fine_hz`` into the expected Welch PSD at ``bins_hz``.

    ``E[P(f_k)] = sum_m S(f_m) (K(f_k - f_m) + K(f_k + f_m)) w_m`` with ``w_m`` the
    quadrature weights (default the uniform spacing), kernel cut at
    :data:`KERNEL_HALF_WIDTH_HZ`.
    """
    if weight_hz is None:
        dfine = fine_hz[1] - fine_hz[0] if fine_hz.size > 1 else grid.df / OVERSAMPLING
        weight_hz = np.full(fine_hz.size, dfine)
    off = bins_hz[:, None] - fine_hz[None, :]
    near = np.abs(off) <= KERNEL_HALF_WIDTH_HZ
    W = np.zeros(off.shape)
    W[near] = hann_kernel(off[near], grid.fs, grid.nperseg)
    img = bins_hz[:, None] + fine_hz[None, :]
    near = img <= KERNEL_HALF_WIDTH_HZ
    W[near] += hann_kernel(img[near], grid.fs, grid.nperseg)
    return W * weight_hz[None, :]


#: Lines: kernel tabulated on +-KERNEL_LINE_BINS bins in steps of 1/KERNEL_TABLE_STEPS bin
#: (linear interpolation, relative error ~1e-4; the side lobes beyond are below -90 dB).
KERNEL_LINE_BINS = 16
KERNEL_TABLE_STEPS = 64
_KERNEL_TABLES: dict = {}


def _kernel_table(fs: float, nperseg: int) -> np.ndarray:
    key = (float(fs), int(nperseg))
    if key not in _KERNEL_TABLES:
        x = np.arange(-KERNEL_LINE_BINS * KERNEL_TABLE_STEPS, KERNEL_LINE_BINS * KERNEL_TABLE_STEPS + 1)
        _KERNEL_TABLES[key] = hann_kernel(x / KERNEL_TABLE_STEPS * fs / nperseg, fs, nperseg)
    return _KERNEL_TABLES[key]


def _kernel_lookup(offset_hz: np.ndarray, grid: WelchGrid) -> np.ndarray:
    table = _kernel_table(grid.fs, grid.nperseg)
    x = offset_hz / grid.df * KERNEL_TABLE_STEPS + KERNEL_LINE_BINS * KERNEL_TABLE_STEPS
    inside = (x >= 0) & (x < table.size - 1)
    i = np.where(inside, x, 0.0).astype(int)
    w = np.where(inside, x - i, 0.0)
    return np.where(inside, (1 - w) * table[i] + w * table[np.minimum(i + 1, table.size - 1)], 0.0)


def line_kernel(bins_hz: np.ndarray, line_hz: np.ndarray, grid: WelchGrid) -> np.ndarray:
    """``K(f_k - f_j) + K(f_k + f_j)`` for bins k and lines j, 1/Hz, shape (n_bins, n_lines).

    Tabulated :func:`hann_kernel` (see :data:`KERNEL_LINE_BINS`).
    """
    line_hz = np.asarray(line_hz, dtype=float)
    return (_kernel_lookup(bins_hz[:, None] - line_hz[None, :], grid)
            + _kernel_lookup(bins_hz[:, None] + line_hz[None, :], grid))


# --------------------------------------------------------------------------------------
# the linear vehicle
# --------------------------------------------------------------------------------------
class VehicleSystem:
    """The linearized vehicle of one case at one speed: transfer from every tyre input.

    Parameters
    ----------
    case : Case
        Its vehicle (with overrides and worn tyres) is linearized.
    speed_kmh : float
        km/h (the tyre slip damping depends on the speed).
    channels : list of str
        Output channels ``<sensor>_<x|y|z>``; every one must belong to a sensor of the
        vehicle.

    Attributes
    ----------
    tyre_names, surfaces : list of str
        Every tyre (driving first) and the beam surface it runs on.
    a : ndarray
        Longitudinal contact position of every tyre, m (front positive).
    driving : ndarray of int
        Indices of the driving tyres.
    rolling_circumference : ndarray
        ``2 pi`` times the loaded radius of every driving tyre, m.
    """

    def __init__(self, case: Case, speed_kmh: float, channels: list[str]):
        self.case = case
        self.speed_kmh = float(speed_kmh)
        self.speed = self.speed_kmh / 3.6
        model = static_model(case, speed_kmh)
        tyres = model.tyres
        self.tyre_names = list(tyres.names)
        self.kinds = [t.kind for t in tyres.tyres]
        self.surfaces = [t.surface for t in tyres.tyres]
        self.a = np.array([t.contact[0] for t in tyres.tyres])
        self.driving = np.asarray(tyres.driving)
        self.rolling_circumference = 2 * np.pi * tyres.r_roll[self.driving]
        lin = linearize(model)
        B, Bd = input_matrices(model)
        self.channels = list(channels)
        self.R = channel_matrix(model, self.channels)
        self.M, self.C, self.K = lin.M, lin.C, lin.K
        self.B, self.Bd = B, Bd
        self.labels = lin.labels
        self.has_bending = model.bending is not None
        self._modal()

    def _modal(self) -> None:
        """Complex modes of the first-order form, for cheap frequency sweeps.

        ``q = V_q diag(1 / (i omega - lambda)) V^-1 [0; M^-1 (B + i omega Bd)] u``; falls
        back to direct solves when the modal matrix is ill-conditioned.
        """
        n = self.M.shape[0]
        Minv = np.linalg.inv(self.M)
        A = np.zeros((2 * n, 2 * n))
        A[:n, n:] = np.eye(n)
        A[n:, :n] = -Minv @ self.K
        A[n:, n:] = -Minv @ self.C
        lam, V = scipy.linalg.eig(A)
        try:
            Vinv = np.linalg.inv(V)
        except np.linalg.LinAlgError:
            Vinv = None
        if Vinv is None or np.linalg.norm(V, 1) * np.linalg.norm(Vinv, 1) > 1e10:
            self.lam = None
            return
        self.lam = lam
        self.L = self.R @ V[:n]                              # (n_ch, 2n)
        load = Vinv[:, n:] @ Minv                            # (2n, n)
        self.P0, self.P1 = load @ self.B, load @ self.Bd     # (2n, n_tyres)

    def driving_names(self) -> list[str]:
        """Names of the driving tyres, in spin order."""
        return [self.tyre_names[i] for i in self.driving]

    def transfer(self, frequency_hz) -> np.ndarray:
        """Acceleration of every channel per m of input under every tyre.

        Parameters
        ----------
        frequency_hz : array_like, shape (n_f,)
            Hz (> 0).

        Returns
        -------
        ndarray of complex, shape (n_f, n_ch, n_tyres)
            ``-omega^2 R (-omega^2 M + i omega C + K)^-1 (B + i omega Bd)``, (m/s^2)/m,
            for ``x(t) = Re(X e^{i omega t})``.
        """
        f = np.asarray(frequency_hz, dtype=float).ravel()
        w = 2 * np.pi * f
        iw = 1j * w
        if self.lam is not None:
            Z = (self.P0[None] + iw[:, None, None] * self.P1[None]) / (iw[:, None, None] - self.lam[None, :, None])
            return -(w ** 2)[:, None, None] * np.matmul(self.L[None], Z)
        out = np.empty((f.size, len(self.channels), self.B.shape[1]), dtype=complex)
        block = 256
        for lo in range(0, f.size, block):
            wb, iwb = w[lo:lo + block], iw[lo:lo + block]
            D = -(wb ** 2)[:, None, None] * self.M + iwb[:, None, None] * self.C + self.K
            F = self.B[None, :, :] + iwb[:, None, None] * self.Bd[None, :, :]
            q = np.linalg.solve(D, F)
            out[lo:lo + block] = -(wb ** 2)[:, None, None] * np.matmul(self.R[None], q)
        return out

    def pattern_transfer(self, frequency_hz, gains, delayed: bool = False) -> np.ndarray:
        """Acceleration of every channel per input pattern, shape (n_f, n_ch, n_pat).

        Parameters
        ----------
        gains : ndarray, shape (n_tyres, n_pat)
            Input under every tyre per pattern, m.
        delayed : bool
            Tyre i meets the pattern a_i / v before the car centre (a track feature).
        """
        f = np.asarray(frequency_hz, dtype=float).ravel()
        G = np.asarray(gains, dtype=float)
        if self.lam is None:
            H = self.transfer(f)
            if delayed:
                H = H * self.delays(f)[:, None, :]
            return np.einsum("fct,tp->fcp", H, G)
        w = 2 * np.pi * f
        iw = 1j * w
        n2 = self.lam.size
        out = np.empty((f.size, len(self.channels), G.shape[1]), dtype=complex)
        if delayed:
            pos, where = np.unique(np.round(self.a, 9), return_inverse=True)
            S = np.zeros((pos.size, self.a.size))
            S[where, np.arange(self.a.size)] = 1.0
        else:
            pos, S = np.zeros(1), np.ones((1, self.a.size))
        # (2n, n_pat, n_pos) per load matrix: tyres at one position share their delay
        Q0 = np.einsum("rt,jt,tp->rpj", self.P0, S, G)
        Q1 = np.einsum("rt,jt,tp->rpj", self.P1, S, G)
        block = max(1, _MAX_MNK // max(n2 * G.shape[1] * pos.size, len(self.channels) * n2 * G.shape[1]))
        for lo in range(0, f.size, block):
            wb, iwb = w[lo:lo + block], iw[lo:lo + block]
            E = np.exp(iwb[None, :] * pos[:, None] / self.speed)               # (n_pos, n_b)
            Z = (Q0 @ E) + iwb * (Q1 @ E)                                      # (2n, n_pat, n_b)
            Z = Z / (iwb[None, None, :] - self.lam[:, None, None])
            Y = (self.L @ Z.reshape(n2, -1)).reshape(len(self.channels), G.shape[1], -1)
            out[lo:lo + block] = (-(wb ** 2) * Y).transpose(2, 0, 1)
        return out

    def delays(self, frequency_hz) -> np.ndarray:
        """``exp(i omega a_i / v)`` per frequency and tyre, shape (n_f, n_tyres): a track
        feature reaches tyre i a_i / v earlier than the car centre."""
        f = np.asarray(frequency_hz, dtype=float).ravel()
        return np.exp(1j * 2 * np.pi * f[:, None] * self.a[None, :] / self.speed)


# --------------------------------------------------------------------------------------
# the track irregularity
# --------------------------------------------------------------------------------------
def track_response_psd(system: VehicleSystem, frequency_hz) -> np.ndarray:
    """PSD of every channel under the case's track irregularity, (m/s^2)^2/Hz, (n_ch, n_f)."""
    f = np.asarray(frequency_hz, dtype=float)
    profiles = track_profiles(system.case, system.surfaces)
    out = np.zeros((len(system.channels), f.size))
    if not profiles or f.size == 0:
        return out
    G = np.stack([p.gains for p in profiles], axis=1)
    H = system.pattern_transfer(f, G, delayed=True)                     # (n_f, n_ch, n_p)
    for k, p in enumerate(profiles):
        S = temporal_track_psd(system.case, p.kind, system.speed, f)
        out += (np.abs(H[:, :, k]) ** 2).T * S[None, :]
    return out
