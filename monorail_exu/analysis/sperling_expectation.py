"""Expected GB 5599 spectral Sperling index of a segment from per-line statistics.

The estimator of :func:`monorail_exu.analysis.sperling.sperling_index` (rectangular
window), ``W = 0.896 S^0.1`` with ``S = sum_k A_k^3 F(f_k) / f_k``, taken over random
line amplitudes ``A_k = |nu_k + Z_k|``: a deterministic part plus circular complex
Gaussian noise. Used by the linear frequency-domain path
(:func:`monorail_exu.linear.path.linear_run_metrics`) and the diagnosis report.

Sources. Sperling index (GB 5599-85 / GB/T 5599-2019): ``docs/references.md`` §1.
Moments of the Rice distribution (sine plus Gaussian noise, raw moments through
Kummer's function 1F1): S. O. Rice, "Mathematical analysis of random noise", Bell
Syst. Tech. J. 24 (1945), part III. Gamma moment matching of a sum of positive
variables: F. E. Satterthwaite, Biometrics Bull. 2 (1946) 110-114.
"""
from __future__ import annotations

import numpy as np
from scipy.special import gammaln, hyp1f1

from monorail_exu.analysis.sperling import SPERLING_CONSTANT_CM, sperling_weighting

__all__ = ["RAYLEIGH_THIRD_MOMENT", "sperling_expectation", "sperling_expected_share"]

#: E[A^3] / E[A^2]^1.5 of a Rayleigh amplitude: Gamma(5/2).
RAYLEIGH_THIRD_MOMENT = float(np.exp(gammaln(2.5)))

_CM3 = 1.0e6  # (m/s^2 -> cm/s^2)^3


def _rice_moments(nu, ms):
    """E[A^3] and E[A^6] of A = |nu + Z|, Z circular complex Gaussian with E|Z|^2 = ms.

    ``E[A^3] = ms^1.5 Gamma(5/2) 1F1(-3/2; 1; -nu^2/ms)`` (Rice 1945, part III; Rayleigh
    ``1.329 ms^1.5`` for nu = 0) and ``E[A^6] = nu^6 + 9 nu^4 ms + 18 nu^2 ms^2 +
    6 ms^3``; ``nu^3`` and ``nu^6`` for ms = 0.
    """
    nu = np.asarray(nu, dtype=float)
    ms = np.asarray(ms, dtype=float)
    nu2 = nu * nu
    pos = ms > 0
    safe = np.where(pos, ms, 1.0)
    m3 = np.where(pos, safe ** 1.5 * RAYLEIGH_THIRD_MOMENT * hyp1f1(-1.5, 1.0, -nu2 / safe), nu2 * nu)
    m6 = nu2 ** 3 + 9 * nu2 ** 2 * ms + 18 * nu2 * ms ** 2 + 6 * ms ** 3
    return m3, m6


def _line_inputs(frequency_hz, random_ms, deterministic_amplitude):
    f = np.asarray(frequency_hz, dtype=float)
    ms = np.broadcast_to(np.asarray(random_ms, dtype=float), f.shape)
    nu = np.broadcast_to(np.asarray(deterministic_amplitude, dtype=float), f.shape)
    if np.any(f <= 0) or np.any(ms < 0) or np.any(nu < 0):
        raise ValueError("frequency_hz must be > 0, random_ms and deterministic_amplitude >= 0")
    return f, ms, nu


def sperling_expected_share(frequency_hz, random_ms, deterministic_amplitude, near, direction="vertical"):
    """Expected share of the spectral Sperling sum in selected lines: ``E[S_near] / E[S]``.

    The linear-path counterpart of
    :func:`monorail_exu.analysis.sperling.sperling_line_share` (which pools the sums
    over segments, so it estimates this ratio of expectations).

    Parameters
    ----------
    frequency_hz, random_ms, deterministic_amplitude, direction
        As in :func:`sperling_expectation`.
    near : array_like of bool, shape (n_k,)
        The lines counted in the numerator.

    Returns
    -------
    float
        ``sum_(k near) w_k E[A_k^3] / sum_k w_k E[A_k^3]`` with ``w_k = F(f_k) / f_k``
        and the Rice moment ``E[A_k^3]``; 0 when the sum vanishes.
    """
    f, ms, nu = _line_inputs(frequency_hz, random_ms, deterministic_amplitude)
    terms = np.asarray(sperling_weighting(f, direction)) / f * _rice_moments(nu, ms)[0]
    total = float(np.sum(terms))
    return float(np.sum(terms[np.asarray(near, dtype=bool)]) / total) if total > 0 else 0.0


def sperling_expectation(frequency_hz, random_ms, deterministic_amplitude=0.0, direction="vertical",
                         statistic="mean"):
    """Expected GB 5599 spectral Sperling index of one segment from per-line statistics.

    The estimator of :func:`monorail_exu.analysis.sperling.sperling_index` (rectangular
    window) is ``W = 0.896 S^0.1``, ``S = sum_k A_k^3 F(f_k) / f_k`` with ``A_k`` the
    peak amplitude of line k in cm/s^2. Per line ``A_k = |nu_k + Z_k|``: a deterministic
    part ``nu_k`` plus a circular complex Gaussian random part with ``E|Z_k|^2 =
    random_ms``, i.e. a Rice amplitude (Rayleigh for nu_k = 0: ``E[A^3] = 1.329
    E[A^2]^1.5``); the lines are taken as independent.

    Parameters
    ----------
    frequency_hz : array_like, shape (n_k,)
        Line frequencies f_k, Hz (> 0).
    random_ms : array_like, shape (n_k,)
        E[A_k^2] of the random part, (m/s^2)^2 (``2 S(f_k) / T`` for a smooth one-sided
        PSD S and segment length T).
    deterministic_amplitude : array_like, shape (n_k,) or float
        nu_k, peak amplitude of the deterministic part in line k, m/s^2.
    direction : {"vertical", "lateral"}
        F(f) of :func:`~monorail_exu.analysis.sperling.sperling_weighting`.
    statistic : {"mean", "of_mean"}
        ``mean``: E[W], what the mean of W over many segments estimates; S is
        approximated by a Gamma variable with its exact mean and variance
        (Satterthwaite), ``E[S^0.1] = theta^0.1 Gamma(kappa + 0.1) / Gamma(kappa)``,
        ``kappa = E[S]^2 / Var S``, ``theta = Var S / E[S]``. ``of_mean``:
        ``0.896 E[S]^0.1``, the W of the expected cubic sum, larger by Jensen's
        inequality: by 1-2 % for a purely random response (the study vehicle's lateral
        channels), by < 0.1 % where an out-of-round line dominates (vertical).

    Returns
    -------
    float
        Sperling index W (dimensionless).

    Notes
    -----
    GB 5599-85 / GB/T 5599-2019 spectral form, ``docs/references.md`` §1; Rice moments:
    S. O. Rice, Bell Syst. Tech. J. 24 (1945), part III. Checked against a Monte-Carlo
    mean of :func:`~monorail_exu.analysis.sperling.sperling_index` (within 0.15 %).
    """
    f, ms, nu = _line_inputs(frequency_hz, random_ms, deterministic_amplitude)
    if statistic not in ("mean", "of_mean"):
        raise ValueError(f"statistic must be 'mean' or 'of_mean', got {statistic!r}")
    w = _CM3 * np.asarray(sperling_weighting(f, direction)) / f
    m3, m6 = _rice_moments(nu, ms)
    mu = float(np.sum(w * m3))
    if mu <= 0:
        return 0.0
    if statistic == "of_mean":
        return float(SPERLING_CONSTANT_CM * mu ** 0.1)
    var = float(np.sum(w * w * np.maximum(m6 - m3 * m3, 0.0)))
    if var <= 1e-14 * mu * mu:
        return float(SPERLING_CONSTANT_CM * mu ** 0.1)
    kappa = mu * mu / var
    theta = var / mu
    return float(SPERLING_CONSTANT_CM * theta ** 0.1 * np.exp(gammaln(kappa + 0.1) - gammaln(kappa)))
