"""Running-safety indicators from tyre normal forces: load ratios, load transfer, side-tyre
force ranges, time without load.

Functions take plain arrays: ``forces`` of shape (n_samples, n_tyres) in N, uniformly
sampled at ``fs`` Hz, with tyre names of :func:`monorail_exu.model.layout.tyre_layout`
(``driving_<bogie>_<axle>_<side>``, ``guide_...``, ``stabilizing_...``).

Definitions (the rubber-tyred counterpart of the wheel-unloading and load-transfer
criteria of rail vehicles, EN 14363 practice of evaluating forces low-pass filtered at
20 Hz; ``docs/references.md``):

* driving-tyre load ratio ``|Q - Q0| / Q0`` per driving tyre and sample, Q the
  filtered normal force, Q0 the tyre's static load;
* load transfer ratio ``|Q_left - Q_right| / (Q_left + Q_right)`` per driving axle;
* the filter: Butterworth low pass of :data:`FILTER_ORDER` at :data:`FILTER_CUTOFF_HZ`
  applied forward and backward (zero phase; gain ``|H|^2``, 1/2 at the cut-off).
"""
from __future__ import annotations

import numpy as np
from scipy import signal

__all__ = [
    "FILTER_CUTOFF_HZ",
    "FILTER_ORDER",
    "LOAD_RATIO_PERCENTILE",
    "load_transfer_ratios",
    "lowpass_forces",
    "lowpass_gain",
    "running_safety_metrics",
]

#: Cut-off of the force low pass, Hz.
FILTER_CUTOFF_HZ = 20.0
#: Order of the Butterworth low pass (applied twice: forward and backward).
FILTER_ORDER = 4
#: Percentile of the driving-tyre load ratio reported beside its maximum.
LOAD_RATIO_PERCENTILE = 99.85


def lowpass_gain(frequency_hz, fs: float, cutoff_hz: float = FILTER_CUTOFF_HZ, order: int = FILTER_ORDER):
    """Amplitude gain of :func:`lowpass_forces` at a frequency (closed form).

    The digital Butterworth filter (bilinear transform, cut-off prewarped) has
    ``|H|^2 = 1 / (1 + (tan(pi f / fs) / tan(pi f_c / fs))^(2 N))``; forward and backward
    filtering applies ``|H|`` twice, so the gain is ``|H|^2``.
    (A. V. Oppenheim and R. W. Schafer, *Discrete-Time Signal Processing*, 3rd ed., 2010, §7.3.)
    """
    ratio = np.tan(np.pi * np.asarray(frequency_hz, dtype=float) / fs) / np.tan(np.pi * cutoff_hz / fs)
    return 1.0 / (1.0 + ratio ** (2 * order))


def lowpass_forces(forces, fs: float, cutoff_hz: float = FILTER_CUTOFF_HZ, order: int = FILTER_ORDER) -> np.ndarray:
    """Zero-phase Butterworth low pass along the time axis (axis 0).

    Parameters
    ----------
    forces : array_like, shape (n_samples, ...)
        Forces, N, sampled at ``fs``.
    fs : float
        Sampling rate, Hz (at least 5 times ``cutoff_hz``).
    cutoff_hz : float
        -3 dB frequency of the single pass, Hz.
    order : int
        Butterworth order of the single pass.

    Returns
    -------
    ndarray
        Filtered forces, N (``scipy.signal.sosfiltfilt``, odd extension at the ends).
    """
    if not fs >= 5.0 * cutoff_hz:
        raise ValueError(f"the {cutoff_hz:g} Hz force filter needs a sampling rate of at least "
                         f"{5 * cutoff_hz:g} Hz, got {fs:g} Hz")
    sos = signal.butter(order, cutoff_hz, btype="low", fs=fs, output="sos")
    return signal.sosfiltfilt(sos, np.asarray(forces, dtype=float), axis=0)


def load_transfer_ratios(forces: np.ndarray, names: list[str]) -> dict[str, np.ndarray]:
    """``|Q_left - Q_right| / (Q_left + Q_right)`` of every driving axle over time.

    Parameters
    ----------
    forces : ndarray, shape (n_samples, n_tyres)
        Normal forces, N.
    names : list of str
        Tyre names; the pairs are ``driving_<bogie>_<axle>_left`` / ``_right``.

    Returns
    -------
    dict
        ``<bogie>_<axle>`` -> ratio per sample (0 where the axle carries nothing).
    """
    index = {n: i for i, n in enumerate(names)}
    out = {}
    for name in names:
        if not (name.startswith("driving_") and name.endswith("_left")):
            continue
        axle = name[len("driving_"):-len("_left")]
        right = index.get(f"driving_{axle}_right")
        if right is None:
            continue
        q_l, q_r = forces[:, index[name]], forces[:, right]
        total = q_l + q_r
        out[axle] = np.divide(np.abs(q_l - q_r), total, out=np.zeros_like(total), where=total > 0)
    return out


def running_safety_metrics(forces, fs: float, names: list[str], static_load_n, record=slice(None)) -> dict:
    """Running-safety indicators of a run from its tyre normal forces.

    The forces are filtered (:func:`lowpass_forces`) over the whole array, then
    evaluated on the samples ``record`` (so that a run-in and a tail before and after the
    record keep the filter's end effects out of it).

    Parameters
    ----------
    forces : array_like, shape (n_samples, n_tyres)
        Normal force of every tyre, N, uniformly sampled at ``fs``.
    fs : float
        Sampling rate, Hz (>= 100 Hz for the 20 Hz filter).
    names : list of str
        Tyre names (see the module docstring).
    static_load_n : array_like, shape (n_tyres,)
        Static normal force Q0 of every tyre, N.
    record : slice or boolean mask
        Samples of the record.

    Returns
    -------
    dict
        ``driving_tyre_load_ratio_max`` and ``driving_tyre_load_ratio_p9985``: max and
        99.85th percentile (linear interpolation, all driving tyres and samples pooled)
        of ``|Q - Q0| / Q0``; ``load_transfer_ratio_max``: max over driving axles and
        samples of ``|Q_left - Q_right| / (Q_left + Q_right)``;
        ``guide_tyre_force_min_n``, ``guide_tyre_force_max_n``,
        ``stabilizing_tyre_force_min_n``, ``stabilizing_tyre_force_max_n``: range of the
        filtered normal force over all tyres of the kind, N; ``tyre_unloaded_s``:
        seconds of the record during which at least one tyre carried no load
        (unfiltered force <= 0). Indicators of a kind the vehicle lacks are left out.
    """
    raw = np.asarray(forces, dtype=float)
    if raw.ndim != 2 or raw.shape[1] != len(names):
        raise ValueError(f"forces must have shape (n_samples, {len(names)}), got {raw.shape}")
    q0 = np.asarray(static_load_n, dtype=float)
    filtered = lowpass_forces(raw, fs)[record]
    raw = raw[record]
    kinds = np.array([n.split("_", 1)[0] for n in names])
    out = {}
    driving = kinds == "driving"
    if driving.any():
        ratio = np.abs(filtered[:, driving] - q0[driving]) / q0[driving]
        out["driving_tyre_load_ratio_max"] = float(ratio.max())
        out["driving_tyre_load_ratio_p9985"] = float(np.percentile(ratio, LOAD_RATIO_PERCENTILE))
    transfer = load_transfer_ratios(filtered, names)
    if transfer:
        out["load_transfer_ratio_max"] = float(max(r.max() for r in transfer.values()))
    for kind in ("guide", "stabilizing"):
        sel = kinds == kind
        if sel.any():
            out[f"{kind}_tyre_force_min_n"] = float(filtered[:, sel].min())
            out[f"{kind}_tyre_force_max_n"] = float(filtered[:, sel].max())
    out["tyre_unloaded_s"] = float(np.count_nonzero(np.any(raw <= 0.0, axis=1)) / fs)
    return out
