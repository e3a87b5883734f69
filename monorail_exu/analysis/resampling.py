"""The anti-aliasing low-pass of a rational rate change (time or distance), one design.

Used by the loggers' importer (a channel brought to the data set's rate) and the order
tracking of the diagnosis (a signal decimated over travelled distance).
"""
from __future__ import annotations

import numpy as np
from scipy.signal import firwin

#: Half-length of the anti-aliasing FIR filter in units of max(up, down) taps.
FILTER_HALF_LENGTH = 32
#: Kaiser window parameter of the anti-aliasing filter.
KAISER_BETA = 9.0


def anti_alias_filter(up: int, down: int) -> np.ndarray:
    """The FIR low-pass of a rate change by up/down (:func:`scipy.signal.resample_poly`'s
    ``window``): cut-off at the lower Nyquist frequency.

    A Kaiser window (beta 9, about 90 dB stop-band attenuation) over
    2 * 32 * max(up, down) + 1 taps: the pass band is flat within 1e-4 up to about
    0.9 of the lower Nyquist frequency (scipy's default, beta 5 over 20 * max taps,
    leaves errors near 1e-3 and lets a DC offset leak into images).
    """
    m = max(up, down)
    return firwin(2 * FILTER_HALF_LENGTH * m + 1, 1.0 / m, window=("kaiser", KAISER_BETA))
