"""Wheel out-of-round: which driving tyre carries which harmonic.

Both methods of the study use the same harmonics (order n, amplitude e, phase phi,
per tyre). Method 1 (``equivalent_irregularity``) adds under tyre i the irregularity
z_i = e cos(2 pi n s / C_i + phi) with s the distance travelled and C_i the tyre's
rolling circumference; method 2 (``radius_deviation``) varies the tyre radius,
R(theta) = R0 + e cos(n theta + phi), with theta the wheel's rotation angle. phi is
the tyre's angular phase at the start in both.

``phase: track_fixed`` reads method 1 literally: one irregularity fixed to the beam,
z(x) = e cos(2 pi n x / C + phi0), that tyre i at longitudinal position x_i in the car
meets at x = s + x_i, i.e. phi_i = 2 pi n x_i / C_i + phi0 (phi0 = ``phase_offset``).
Method 2 gives the wheel the same initial angle, so both describe one pattern.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from monorail_exu.config.case import WheelsSection

AXLE_GROUPS = ("axle_front_1", "axle_front_2", "axle_rear_1", "axle_rear_2")


@dataclass(frozen=True)
class Harmonic:
    """One out-of-round harmonic on one driving tyre."""

    tyre: int          # index among the driving tyres (their spin index)
    order: int
    amplitude: float   # m
    phase: float       # rad


def tyre_group(group: str, names: list[str]) -> list[int]:
    """Indices of the driving tyres a group name selects.

    ``all``, ``bogie_front``, ``bogie_rear``, ``axle_front_1`` (front bogie, leading
    axle), ..., or one tyre's name such as ``driving_front_1_left``.
    """
    if group == "all":
        return list(range(len(names)))
    if group.startswith("bogie_"):
        b = group.split("_", 1)[1]
        return [i for i, n in enumerate(names) if n.startswith(f"driving_{b}_")]
    if group.startswith("axle_"):
        _, b, a = group.split("_")
        return [i for i, n in enumerate(names) if n.startswith(f"driving_{b}_{a}_")]
    if group in names:
        return [names.index(group)]
    raise ValueError(f"unknown tyre group '{group}'")


def track_fixed_phase(order: int, position: float, circumference: float, offset: float = 0.0) -> float:
    """Phase of a tyre under an irregularity fixed to the beam, rad.

    Parameters
    ----------
    order : int
        Harmonic order n.
    position : float
        The tyre's longitudinal contact position in the car x_i, m (front positive).
    circumference : float
        Its rolling circumference C_i, m.
    offset : float
        ``phase_offset`` phi0, rad.

    Returns
    -------
    float
        ``2 pi n x_i / C_i + phi0``: z(s + x_i) of z(x) = e cos(2 pi n x / C + phi0), so
        every tyre sees the leading tyre's input delayed by (x_lead - x_i) / v.
    """
    return float(2 * np.pi * order * position / circumference + offset)


def resolve_harmonics(wheels: WheelsSection, names: list[str], positions=None,
                      circumferences=None) -> list[Harmonic]:
    """Per-tyre harmonics of a case's ``wheels`` section.

    ``phase: in_phase`` gives every selected tyre phase 0 (the worst case: all tyres
    of a bogie push together), ``random`` draws each tyre's phase uniformly in
    [0, 2 pi) from ``wheels.seed``, ``track_fixed`` gives tyre i the phase
    :func:`track_fixed_phase`, a number is used for every selected tyre.

    Parameters
    ----------
    wheels : WheelsSection
    names : list of str
        Driving tyre names, in spin-index order.
    positions, circumferences : array_like, optional
        Longitudinal contact position x_i (m) and rolling circumference C_i (m) of each
        driving tyre, same order; needed only by ``track_fixed``.
    """
    rng = np.random.default_rng(wheels.seed)
    out: list[Harmonic] = []
    for d in wheels.out_of_round:
        if d.phase == "track_fixed" and (positions is None or circumferences is None):
            raise ValueError("phase: track_fixed needs the driving tyres' positions and rolling circumferences")
        groups = [d.tyres] if isinstance(d.tyres, str) else d.tyres
        selected = sorted({i for g in groups for i in tyre_group(g, names)})
        for i in selected:
            if d.phase == "in_phase":
                phase = 0.0
            elif d.phase == "random":
                phase = float(rng.uniform(0.0, 2 * np.pi))
            elif d.phase == "track_fixed":
                phase = track_fixed_phase(d.order, float(positions[i]), float(circumferences[i]),
                                          d.phase_offset or 0.0)
            else:
                phase = float(d.phase)
            out.append(Harmonic(i, d.order, d.amplitude_mm * 1e-3, phase))
    return out


def harmonic_sum(harmonics: list[Harmonic], n_tyres: int, angle: np.ndarray):
    """Radius deviation and its derivative with respect to the angle, per tyre.

    Parameters
    ----------
    angle : ndarray, shape (..., n_tyres)
        Rotation angle of each tyre, rad.

    Returns
    -------
    dR, dR_dtheta : ndarray, same shape as ``angle``
    """
    dR = np.zeros_like(angle)
    dRt = np.zeros_like(angle)
    for h in harmonics:
        arg = h.order * angle[..., h.tyre] + h.phase
        dR[..., h.tyre] += h.amplitude * np.cos(arg)
        dRt[..., h.tyre] -= h.amplitude * h.order * np.sin(arg)
    return dR, dRt


def in_phase_equivalent(harmonics: list[Harmonic], names: list[str], order: int) -> dict[str, float]:
    """In-phase equivalent runout amplitude per bogie, m: |sum_j e_j exp(i phi_j)| / n."""
    out = {}
    for b in ("front", "rear"):
        idx = tyre_group(f"bogie_{b}", names)
        total = sum(h.amplitude * np.exp(1j * h.phase) for h in harmonics if h.order == order and h.tyre in idx)
        out[b] = float(abs(total) / len(idx))
    return out
