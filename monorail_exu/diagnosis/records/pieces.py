"""Runs at varying speed (the measurement format's column ``speed_kmh``): their pieces.

A run whose speed stays within :data:`SPEED_TOLERANCE` of its mean is one record at its
mean speed; one that leaves it is cut into consecutive pieces, each within the tolerance
of its own mean (docs/diagnosis-output.md, "Runs at varying speed"). The vehicle's own
acceleration is removed from the longitudinal channels below the band.

Samples slower than :data:`MIN_SPEED_KMH` are in no record: at that speed the shortest
wavelength the catalogue knows (a twelfth of a tyre's circumference, 0.25 m; the track
band ends at 0.5 m) lies below the band's lowest frequency, 0.5 Hz, so no line of the
band can be resolved there, and the model's speed-dependent terms (the tyres' slip
damping C / v) have no limit at standstill. A run is cut at them
(:func:`moving_stretches`): a run braking to standstill keeps its moving part, a speed
sensor's dropout cuts the run in two.
"""
from __future__ import annotations

import numpy as np

from monorail_exu.diagnosis.records.record import Record, slice_name, start_position_of
from monorail_exu.diagnosis.records.welch import measured_psd, welch_grid
from monorail_exu.files.measurement import Measurement
from monorail_exu.response import Response

#: A record is compared with the model at its mean speed when its speed stays within
#: this fraction of that mean (docs/diagnosis-output.md, "Runs at varying speed").
SPEED_TOLERANCE = 0.05
#: The lowest speed at which a line of the band can be resolved: 0.25 m (the shortest
#: wavelength of the catalogue) times 0.5 Hz (the band's lowest frequency), km/h.
MIN_SPEED_KMH = 0.125 * 3.6


def speed_samples_kmh(response: Response) -> np.ndarray | None:
    """The per-sample speed of a run at varying speed, km/h (None at a constant speed)."""
    v = getattr(response, "speed_samples_kmh", None)
    return None if v is None else np.asarray(v, dtype=float)


def has_varying_speed(measurement: Measurement) -> bool:
    """Whether any run of the data set carries a per-sample speed."""
    return any(speed_samples_kmh(r) is not None for r in measurement.runs)


#: The run's own acceleration is removed from its longitudinal channels below this, Hz.
OWN_ACCELERATION_CUTOFF_HZ = 0.5
#: Confidence at which a channel's coherence with the run's own acceleration in the band
#: is taken as real (:func:`without_coherent_own_acceleration`).
COHERENCE_CONFIDENCE = 0.999


def own_acceleration(speed_kmh: np.ndarray, fs: float) -> np.ndarray:
    """The vehicle's own acceleration below the band, m/s^2: ``dv/dt`` of a per-sample
    speed (central differences) low-passed at :data:`OWN_ACCELERATION_CUTOFF_HZ`
    (4th-order Butterworth, zero phase, so that a speed sensor's noise stays out of the
    band)."""
    from scipy import signal

    a = np.gradient(np.asarray(speed_kmh, dtype=float) / 3.6) * fs
    sos = signal.butter(4, OWN_ACCELERATION_CUTOFF_HZ, fs=fs, output="sos")
    return signal.sosfiltfilt(sos, a, padlen=min(a.size - 1, 3 * (2 * len(sos) + 1)))


def moving_own_acceleration(speed_kmh: np.ndarray, fs: float) -> np.ndarray:
    """:func:`own_acceleration` of each moving stretch of a run on its own, m/s^2, zero at
    every sample slower than :data:`MIN_SPEED_KMH`.

    A speed column that ends in standstill or drops out steps to zero between two samples;
    the zero-phase low-pass of one ``dv/dt`` over the whole run would spread that step's
    deceleration over seconds of the moving part before it (up to 2.3 m/s^2 between 2 s
    and 1 s before a step from 60 km/h), an acceleration the car never had.
    """
    v = np.asarray(speed_kmh, dtype=float)
    a = np.zeros_like(v)
    for i0, i1 in moving_stretches(v, 2):
        a[i0:i1] = own_acceleration(v[i0:i1], fs)
    return a


def channels_without_own_acceleration(run: Response, channels: list[str]) -> dict[str, np.ndarray]:
    """A run's channels with its own longitudinal acceleration removed below the band.

    A longitudinal accelerometer of a car that changes speed reads the acceleration
    ``dv/dt`` of the whole vehicle (a signal no track model holds); below the band the
    bodies follow it quasi-statically, and its Welch leakage would swamp the band's lowest
    bins. :func:`own_acceleration` is subtracted from every ``*_x`` channel. A run at
    constant speed is returned unchanged.
    """
    v = speed_samples_kmh(run)
    out = {ch: np.asarray(run.channels[ch], dtype=float) for ch in channels}
    if v is None:
        return out
    a = moving_own_acceleration(v, float(run.sample_rate_hz))
    for ch in channels:
        if ch.endswith("_x"):
            out[ch] = out[ch] - a
    return out


def without_coherent_own_acceleration(psd: np.ndarray, data: dict, speed_kmh: np.ndarray, fs: float,
                                      channels: list[str]) -> np.ndarray:
    """Welch PSDs of a record at varying speed with the part coherent with its own
    acceleration in the band removed: the residual spectrum ``S_xx (1 - gamma^2)``
    (Bendat and Piersol, *Random Data*, 4th ed., section 7.3, conditioned spectra).

    The reference is the vehicle's acceleration ``dv/dt`` from the speed column above what
    :func:`own_acceleration` already removes below the band. The bodies answer it through
    their surge and pitch dynamics (a speed that changes in steps, as a piecewise-linear
    profile does, rings the car body at its surge modes, about 2 Hz), a response no track
    model holds. Only bins whose coherence ``gamma^2`` exceeds the bound a record of
    independent signals exceeds with probability 1 - :data:`COHERENCE_CONFIDENCE`,
    ``1 - (1 - confidence)^(1 / (n_d - 1))`` with ``n_d = 0.9 K`` independent averages
    (Hann, 50 % overlap), are changed; a smooth speed leaves every bin as it is.

    Parameters
    ----------
    psd : ndarray, shape (n_channels, n_f)
        The record's Welch PSDs of ``data``.
    data : dict of str to ndarray
        The record's channels (own acceleration below the band removed from ``*_x``).
    speed_kmh : ndarray
        The record's speed at every sample, km/h.
    """
    from scipy import signal

    from monorail_exu.diagnosis.records.welch import OVERLAP, SEGMENT_S

    a = np.gradient(np.asarray(speed_kmh, dtype=float) / 3.6) * fs
    reference = a - own_acceleration(speed_kmh, fs)
    nperseg = int(round(SEGMENT_S * fs))
    if reference.size < nperseg or not np.any(reference):
        return psd
    kw = dict(fs=fs, window="hann", nperseg=nperseg, noverlap=int(round(OVERLAP * nperseg)), detrend="constant",
              scaling="density")
    _, p_rr = signal.welch(reference, **kw)
    n_d = 0.9 * (1 + (reference.size - nperseg) // (nperseg - kw["noverlap"]))
    if n_d <= 1.0:
        return psd
    bound = 1.0 - (1.0 - COHERENCE_CONFIDENCE) ** (1.0 / (n_d - 1.0))
    out = psd.copy()
    for j, ch in enumerate(channels):
        _, p_xr = signal.csd(data[ch], reference, **kw)
        den = psd[j] * p_rr
        gamma2 = np.where(den > 0, np.abs(p_xr) ** 2 / np.where(den > 0, den, 1.0), 0.0)
        coherent = gamma2 > bound
        out[j, coherent] = psd[j, coherent] * (1.0 - np.minimum(gamma2[coherent], 1.0))
    return out


def moving_stretches(speed_kmh: np.ndarray, min_samples: int) -> list[tuple[int, int]]:
    """The stretches ``[i0, i1)`` of a run at :data:`MIN_SPEED_KMH` or faster that are at
    least ``min_samples`` long (a shorter one, and every slower sample, is in no record)."""
    moving = np.concatenate(([False], np.asarray(speed_kmh, dtype=float) >= MIN_SPEED_KMH, [False]))
    edges = np.flatnonzero(np.diff(moving.astype(np.int8)))
    return [(int(a), int(b)) for a, b in zip(edges[0::2], edges[1::2]) if b - a >= min_samples]


def within_tolerance(speed_kmh: np.ndarray, tolerance: float = SPEED_TOLERANCE) -> bool:
    """Whether a speed stays within ``tolerance`` of its mean."""
    m = float(np.mean(speed_kmh))
    return bool(np.max(speed_kmh) <= (1 + tolerance) * m and np.min(speed_kmh) >= (1 - tolerance) * m)


def speed_pieces(speed_kmh: np.ndarray, min_samples: int, tolerance: float = SPEED_TOLERANCE
                 ) -> list[tuple[int, int]]:
    """Consecutive sample ranges of a run, each within ``tolerance`` of its own mean speed.

    Greedy from the start: each piece is the longest stretch from its first sample whose
    speed stays within the tolerance of its own mean. A piece shorter than ``min_samples``
    (the diagnosis uses :func:`min_duration_s`) is grown to that length (its speed then
    leaves the tolerance: a run accelerating faster than ``2 tolerance v / T_min``), a
    last piece shorter than that joins the one before, and a run within the tolerance or
    shorter than two pieces stays whole.

    Parameters
    ----------
    speed_kmh : ndarray, shape (n,)
        Speed at every sample, km/h.
    min_samples : int
        Fewest samples of a piece.

    Returns
    -------
    list of (int, int)
        ``[i0, i1)`` of every piece, covering the run.
    """
    v = np.asarray(speed_kmh, dtype=float)
    n = v.size
    if within_tolerance(v, tolerance) or n < 2 * min_samples:
        return [(0, n)]
    out = []
    i0 = 0
    while i0 < n:
        w = v[i0:]
        mean = np.cumsum(w) / np.arange(1, w.size + 1)
        ok = (np.maximum.accumulate(w) <= (1 + tolerance) * mean) & (np.minimum.accumulate(w) >= (1 - tolerance) * mean)
        length = max(int(np.flatnonzero(ok)[-1]) + 1, min_samples)
        i1 = min(n, i0 + length)
        if i1 - i0 < min_samples and out:
            out[-1] = (out[-1][0], n)
            break
        out.append((i0, i1))
        i0 = i1
    return out


def piece_record(run: Response, run_index: int, i0: int, i1: int, channels: list[str],
                 global_channels: list[str], role: str = "run", name: str | None = None,
                 held_hz: float | None = None) -> Record:
    """The record of samples ``[i0, i1)`` of a run at varying speed, at its own mean
    speed, named ``run_profile.csv[t0:t1]`` (seconds) unless ``name`` is given; its start
    position is the run's plus the distance travelled to ``i0``, its Welch grid carries its
    speed distribution (:func:`~.welch.welch_grid`)."""
    from monorail_exu.analysis.spectra import travelled_distance

    fs = float(run.sample_rate_hz)
    v = speed_samples_kmh(run)
    whole = channels_without_own_acceleration(run, channels)
    data = {ch: whole[ch][i0:i1] for ch in channels}
    psd = without_coherent_own_acceleration(np.array([measured_psd(data[ch], fs) for ch in channels]), data,
                                            v[i0:i1], fs, channels)
    x0 = start_position_of(run)
    if x0 is not None:
        x0 = float(x0) + (float(travelled_distance(v[:i0 + 1] / 3.6, i0 + 1, fs)[-1]) if i0 > 0 else 0.0)
    if name is None:
        name = slice_name(run.name, round(i0 / fs, 3), round(i1 / fs, 3))
    return Record(name, run.name, run_index, float(np.mean(v[i0:i1])), fs, i0 / fs, list(channels), data,
                  welch_grid(fs, i1 - i0, v[i0:i1], held_hz), psd, x0, role,
                  np.array([global_channels.index(c) for c in channels], dtype=int), v[i0:i1].copy())
