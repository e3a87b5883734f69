"""Modes of the linearized vehicle (the ``modes`` command): eigen-analysis and labels.

The linear model ``M q'' + C q' + K q = f`` comes from
:func:`monorail_exu.model.linearize.linearize`; its first-order form ``x' = A x``,
``x = (q, q')``, is decomposed here, for the modes and for the frequency sweeps of
:class:`monorail_exu.linear.system.LinearSystem`.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from monorail_exu.config.case import Case
from monorail_exu.model.from_case import model_for_case
from monorail_exu.model.linearize import LinearModel, linearize


@dataclass
class Mode:
    """One vibration mode: its dominant motion, undamped natural frequency, damping.

    Attributes
    ----------
    label : str
        Coordinate with the largest share of the mode's kinetic energy
        (``carbody_bounce``, ``bogie_front_pitch``, ...).
    frequency_hz : float
        Undamped natural frequency ``|lambda| / 2 pi``, Hz.
    damping_ratio : float
        ``-Re(lambda) / |lambda|``.
    shape : ndarray of complex, shape (n,)
        Displacement part of the eigenvector, per coordinate.
    energy_shares : dict
        The mode's kinetic energy shares (0..1, summing to 1) per body and motion:
        ``{"carbody": {"bounce": 0.91, "pitch": 0.02, ...}, "bogie_front": {...},
        "other": {"spin_3": ...}}`` (:func:`energy_shares`).
    """

    label: str
    frequency_hz: float
    damping_ratio: float
    shape: np.ndarray
    energy_shares: dict = field(default_factory=dict)

    def as_dict(self) -> dict:
        return {"label": self.label, "frequency_hz": round(float(self.frequency_hz), 4),
                "damping_ratio": round(float(self.damping_ratio), 4), "energy_shares": self.energy_shares}


#: A rigid body's coordinate label: ``carbody_bounce``, ``bogie_front_pitch``.
BODY_MOTION = re.compile(r"^((?:car\d+_)?(?:carbody|bogie_[a-z]+))_(surge|lateral|bounce|roll|pitch|yaw)$")
#: Shares below this are left out of :func:`energy_shares` (rounded to 4 decimals).
SHARE_SHOWN = 5e-4


def energy_shares(energy: np.ndarray, labels: list[str]) -> dict:
    """Kinetic energy per coordinate (``|shape_i|^2 M_ii``) as shares per body and motion.

    Parameters
    ----------
    energy : ndarray, shape (n,)
        The mode's kinetic energy per coordinate (any unit).
    labels : list of str
        Coordinate labels (:attr:`LinearModel.labels`).

    Returns
    -------
    dict
        ``{body: {motion: share}}`` for the rigid bodies' coordinates, ``{"other": {label: share}}``
        for the rest (wheel spin, bending, lag states); shares rounded to 4 decimals, those below
        :data:`SHARE_SHOWN` left out.
    """
    total = float(np.sum(energy))
    shares: dict = {}
    for label, e in zip(labels, energy):
        share = float(e) / total if total > 0 else 0.0
        if share < SHARE_SHOWN:
            continue
        m = BODY_MOTION.match(label)
        body, motion = (m.group(1), m.group(2)) if m else ("other", label)
        shares.setdefault(body, {})[motion] = round(share, 4)
    return shares


def first_order_eig(linear: LinearModel) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Eigen-decomposition of the first-order form ``x' = A x``, ``x = (q, q')``.

    ``A = [[0, I], [-M^-1 K, -M^-1 C]]``.

    Returns
    -------
    lam : ndarray of complex, shape (2n,)
        Eigenvalues, 1/s.
    V : ndarray of complex, shape (2n, 2n)
        Right eigenvectors (columns); rows ``:n`` displacement, ``n:`` velocity.
    Minv : ndarray, shape (n, n) or None
        ``M^-1``; None when the model has massless coordinates (the tyres' slip lag
        states, first order): then ``x = (q, q'_m)`` holds the velocities of the
        massive coordinates only, and the massless ones follow from their own rows,
        ``C_zz z' = -K_z q - C_zm q'_m`` (no inertia).
    """
    n = linear.M.shape[0]
    z = massless(linear)
    if z.size:
        return (*first_order_eig_massless(linear, z)[:2], None)
    Minv = np.linalg.inv(linear.M)
    A = np.zeros((2 * n, 2 * n))
    A[:n, n:] = np.eye(n)
    A[n:, :n] = -Minv @ linear.K
    A[n:, n:] = -Minv @ linear.C
    lam, V = scipy.linalg.eig(A)
    return lam, V, Minv


def massless(linear: LinearModel) -> np.ndarray:
    """Indices of the coordinates without mass (zero row and column of M)."""
    M = linear.M
    return np.flatnonzero(~(np.any(M != 0.0, axis=0) | np.any(M != 0.0, axis=1)))


def first_order_eig_massless(linear: LinearModel, z: np.ndarray):
    """:func:`first_order_eig` with massless coordinates ``z`` (first-order states).

    ``x = (q, q'_m)``, ``x' = A x + G f`` for generalized forces f.

    Returns
    -------
    lam : ndarray of complex, shape (n + n_m,)
    V : ndarray of complex, shape (n + n_m, n + n_m)
        Right eigenvectors; rows ``:n`` displacement of every coordinate.
    G : ndarray, shape (n + n_m, n)
        Input matrix of the generalized forces.
    """
    n = linear.M.shape[0]
    m = np.setdiff1d(np.arange(n), z)
    M, C, K = linear.M, linear.C, linear.K
    if np.any(C[np.ix_(m, z)] != 0.0):
        raise ValueError("a massless coordinate's rate acts on a massive one: not a first-order state")
    Czz_inv = np.linalg.inv(C[np.ix_(z, z)])
    nm = m.size
    A = np.zeros((n + nm, n + nm))
    # q'_m = p; z' = -Czz^-1 (K_z q + C_zm p); p' = -M_mm^-1 (K_m q + C_mm p)
    A[m, n + np.arange(nm)] = 1.0
    A[np.ix_(z, np.arange(n))] = -Czz_inv @ K[z]
    A[np.ix_(z, n + np.arange(nm))] = -Czz_inv @ C[np.ix_(z, m)]
    Mmm_inv = np.linalg.inv(M[np.ix_(m, m)])
    A[n:, :n] = -Mmm_inv @ K[m]
    A[n:, n:] = -Mmm_inv @ C[np.ix_(m, m)]
    G = np.zeros((n + nm, n))
    G[np.ix_(z, z)] = Czz_inv
    G[n:, m] = Mmm_inv
    lam, V = scipy.linalg.eig(A)
    return lam, V, G


def modes(linear: LinearModel, min_frequency_hz: float = 0.05) -> list[Mode]:
    """Oscillatory modes of the damped linear model, lowest first.

    Each mode is labelled by the coordinate with the largest share of its kinetic
    energy (``carbody_bounce``, ``bogie_front_pitch``, ...). Overdamped and
    quasi-static motions (wheel spin, the mean-position restraint below
    ``min_frequency_hz``, Hz) are left out.
    """
    n = linear.M.shape[0]
    lam, vec, _ = first_order_eig(linear)
    out = []
    mdiag = np.diag(linear.M)
    for i in np.flatnonzero(lam.imag > 1e-9):
        w = abs(lam[i])
        zeta = -lam[i].real / w
        f = w / (2 * np.pi)
        if f < min_frequency_hz or zeta >= 1.0:
            continue
        shape = vec[:n, i]
        energy = np.abs(shape) ** 2 * mdiag
        out.append((f, zeta, shape, energy))
    out.sort(key=lambda m: m[0])
    result = []
    used: set[str] = set()
    for f, zeta, shape, energy in out:
        label = linear.labels[int(np.argmax(energy))]
        if label.startswith("spin_") or re.match(r"car\d+_spin_", label):
            continue
        result.append(Mode(_unique_label(label, used), f, zeta, shape, energy_shares(energy, linear.labels)))
    return result


def _unique_label(label: str, used: set[str]) -> str:
    """Front and rear bogies move together in pairs of modes: name the pair's second
    mode after the other bogie; any other repeat gets a running number."""
    if label in used:
        for a, b in (("front", "rear"), ("rear", "front")):
            other = label.replace(f"bogie_{a}_", f"bogie_{b}_")
            if f"bogie_{a}_" in label and other not in used:
                label = other
                break
        else:
            k = 2
            while f"{label}_{k}" in used:
                k += 1
            label = f"{label}_{k}"
    used.add(label)
    return label


def case_linear_model(case: Case, speed_kmh: float) -> LinearModel:
    """Linear model (M, C, K) of the case's vehicle at one speed (km/h)."""
    return linearize(model_for_case(case, speed_kmh))


def case_modes(case: Case, speed_kmh: float) -> list[Mode]:
    """Modes of the case's vehicle at one speed (km/h), lowest first."""
    return modes(case_linear_model(case, speed_kmh))
