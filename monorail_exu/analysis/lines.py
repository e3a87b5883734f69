"""Amplitude of a spectral line of known frequency (least-squares sine fit)."""
from __future__ import annotations

import numpy as np


def line_amplitude(x, fs: float, frequency_hz: float) -> float:
    """Peak amplitude of the sinusoid of a known frequency in a record.

    Least-squares fit of ``a cos(2 pi f t) + b sin(2 pi f t) + c`` over the whole
    record; returns ``sqrt(a^2 + b^2)`` in the units of ``x``. Unlike a DFT bin it has
    no scalloping loss when the frequency falls between bins (a wheel-defect line at
    v / C rarely sits on a bin).

    Parameters
    ----------
    x : array_like, shape (n,)
        Signal (e.g. acceleration in m/s^2), uniformly sampled.
    fs : float
        Sampling rate, Hz.
    frequency_hz : float
        Frequency of the line, Hz (0 < f < fs / 2).

    Examples
    --------
    >>> t = np.arange(2000) / 200.0
    >>> round(line_amplitude(0.3 * np.sin(2 * np.pi * 5.603 * t + 1.0), 200.0, 5.603), 6)
    0.3
    """
    x = np.asarray(x, dtype=float)
    if not 0 < frequency_hz < fs / 2:
        raise ValueError(f"frequency_hz must lie in (0, {fs / 2:g}) Hz, got {frequency_hz!r}")
    t = np.arange(len(x)) / fs
    w = 2 * np.pi * frequency_hz
    A = np.column_stack([np.cos(w * t), np.sin(w * t), np.ones_like(t)])
    coef, *_ = np.linalg.lstsq(A, x, rcond=None)
    return float(np.hypot(coef[0], coef[1]))
