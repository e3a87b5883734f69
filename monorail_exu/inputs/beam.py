"""Deterministic features of the track beam: span sag and local defects.

Both are vertical profiles of the running surfaces (m, along the outward normal,
negative = the surface lies lower) with their slope, added to the random
irregularity under every driving tyre.
"""
from __future__ import annotations

import numpy as np

#: Mid-span value of xi - 2 xi^3 + xi^4, the deflection shape of a simply supported
#: beam under uniform load (creep sag between piers).
_SAG_MID = 0.3125


def span_sag(x, span_m: float, amplitude: float):
    """Periodic sag between piers: z = -A (xi - 2 xi^3 + xi^4) / 0.3125, xi = frac(x / L).

    Zero at every pier, -A at mid-span; its fundamental wavelength is the span, its
    harmonics k / span belong to it.

    Returns
    -------
    z, slope : ndarray
        m and m/m.
    """
    xi = np.mod(np.asarray(x, dtype=float) / span_m, 1.0)
    z = -amplitude * (xi - 2 * xi**3 + xi**4) / _SAG_MID
    slope = -amplitude * (1 - 6 * xi**2 + 4 * xi**3) / (_SAG_MID * span_m)
    return z, slope


def local_dip(x, position_m: float, depth: float, length_m: float):
    """A raised-cosine dip of ``depth`` (m) and ``length_m`` centred at ``position_m``."""
    x = np.asarray(x, dtype=float)
    arg = 2 * np.pi * (x - position_m) / length_m
    inside = np.abs(x - position_m) < length_m / 2
    z = np.where(inside, -depth * 0.5 * (1 + np.cos(arg)), 0.0)
    slope = np.where(inside, depth * np.pi / length_m * np.sin(arg), 0.0)
    return z, slope


def beam_features(track):
    """A function x -> (z, slope) of a case's ``track.beam_span`` and
    ``track.local_defects``, or None when there are none."""
    parts = []
    if track.beam_span is not None and track.beam_span.amplitude_mm > 0:
        span = track.beam_span
        parts.append(lambda x, s=span: span_sag(x, s.span_m, s.amplitude_mm * 1e-3))
    for d in track.local_defects:
        parts.append(lambda x, d=d: local_dip(x, d.position_m, d.depth_mm * 1e-3, d.length_m))
    if not parts:
        return None

    def features(x):
        z = np.zeros(np.shape(x))
        slope = np.zeros(np.shape(x))
        for f in parts:
            dz, ds = f(x)
            z += dz
            slope += ds
        return z, slope

    return features
