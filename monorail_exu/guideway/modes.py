"""The modes of one beam group: closed form for a simply supported span, else finite elements.

Simply supported on rigid supports (Euler-Bernoulli beam, fork bearings; Frýba, *Vibration
of Solids and Structures under Moving Loads*, 3rd ed., 1999, §1.2; docs/references.md §15):

- vertical and lateral bending: f_n = n^2 pi / (2 L^2) sqrt(EI / m),
  phi_n(x) = sqrt(2 / (m L)) sin(n pi x / L);
- torsion about the shear centre: f_n = n / (2 L) sqrt(GJ / (rho I_p)),
  theta_n(x) = sqrt(2 / (rho I_p L)) sin(n pi x / L).

Continuous groups and flexible piers take the small beam model of
:mod:`monorail_exu.guideway.beam_fe`. Either way a group's modes are tabulated at its nodes
(values and slopes) and evaluated by cubic Hermite interpolation, which for the closed
forms, at 8 or more elements per half wave, lies within 2e-5 of the sine and 5e-4 of its
slope (the linear torsion elements' slopes are their values' second-order differences,
so that twist and its rate of change along the beam read smoothly). Every mode is mass-normalised:
integral of m phi^2 dx (rho I_p theta^2 for torsion) plus the pier masses' share is 1.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import linalg

from monorail_exu.guideway.beam import FAMILIES, LATERAL, TORSION, VERTICAL, BeamGroup
from monorail_exu.guideway.beam_fe import FamilyModel, hermite_basis


def bending_frequency_hz(n, span_m: float, stiffness: float, mass_per_m: float):
    """f_n = n^2 pi / (2 L^2) sqrt(EI / m) of a simply supported Euler-Bernoulli span, Hz.

    Examples
    --------
    The Chongqing section over 22 m (EI 8.606e9 N m^2, 3300 kg/m): 5.24 Hz.
    """
    return np.asarray(n) ** 2 * np.pi / (2 * span_m**2) * np.sqrt(stiffness / mass_per_m)


def torsion_frequency_hz(n, span_m: float, stiffness: float, inertia_per_m: float):
    """f_n = n / (2 L) sqrt(GJ / (rho I_p)) of a span held against twist at both ends, Hz."""
    return np.asarray(n) / (2 * span_m) * np.sqrt(stiffness / inertia_per_m)


@dataclass(frozen=True)
class GroupModes:
    """The modes of one beam group up to a frequency, tabulated at its nodes.

    Attributes
    ----------
    group : BeamGroup
    family : ndarray of int, shape (k,)
        0 vertical, 1 lateral, 2 torsion (:data:`~monorail_exu.guideway.beam.FAMILIES`).
    order : ndarray of int, shape (k,)
        1 for a family's lowest mode, 2 for the next, ...
    frequency_hz : ndarray, shape (k,)
        Undamped natural frequencies, ascending.
    nodes : ndarray, shape (n,)
        Node positions from the group's start, m.
    values, slopes : ndarray, shape (k, n)
        Mode shapes at the nodes (m or rad per unit modal coordinate) and their x-derivatives.
    method : str
        ``closed_form`` or ``finite_element``.
    """

    group: BeamGroup
    family: np.ndarray
    order: np.ndarray
    frequency_hz: np.ndarray
    nodes: np.ndarray
    values: np.ndarray
    slopes: np.ndarray
    method: str

    @property
    def count(self) -> int:
        return len(self.frequency_hz)

    def labels(self) -> list[str]:
        """``vertical_1``, ``lateral_2``, ... per mode."""
        return [f"{FAMILIES[f]}_{n}" for f, n in zip(self.family, self.order)]

    def shapes(self, s):
        """Every mode's shape and slope at positions s (m from the group's start).

        Returns
        -------
        phi, dphi : ndarray, shape (len(s), k)
            Zero outside the group.
        """
        s = np.atleast_1d(np.asarray(s, dtype=float))
        inside = (s >= 0) & (s <= self.group.length)
        element = np.clip(np.searchsorted(self.nodes, s, side="right") - 1, 0, len(self.nodes) - 2)
        length = self.nodes[element + 1] - self.nodes[element]
        xi = np.clip((s - self.nodes[element]) / length, 0.0, 1.0)
        n, dn = hermite_basis(xi, length)
        v0, v1 = self.values[:, element], self.values[:, element + 1]     # (k, len(s))
        s0, s1 = self.slopes[:, element], self.slopes[:, element + 1]
        phi = n[0] * v0 + n[1] * s0 + n[2] * v1 + n[3] * s1
        dphi = dn[0] * v0 + dn[1] * s0 + dn[2] * v1 + dn[3] * s1
        return np.where(inside, phi, 0.0).T, np.where(inside, dphi, 0.0).T


def _closed_form(group: BeamGroup, max_frequency_hz: float, per_span: int) -> GroupModes:
    span = group.spans_m[0]
    nodes = group.nodes(per_span)
    rows = []
    for family in (VERTICAL, LATERAL, TORSION):
        stiffness, inertia = group.family_constants(family)
        frequency = torsion_frequency_hz if family == TORSION else bending_frequency_hz
        n = 1
        while (f := float(frequency(n, span, stiffness, inertia))) <= max_frequency_hz:
            amplitude = np.sqrt(2.0 / (inertia * span))
            wave = n * np.pi / span
            rows.append((f, family, n, amplitude * np.sin(wave * nodes), amplitude * wave * np.cos(wave * nodes)))
            n += 1
    return _tabulated(group, rows, nodes, "closed_form")


def _finite_element(group: BeamGroup, max_frequency_hz: float, per_span: int) -> GroupModes:
    rows = []
    for family in (VERTICAL, LATERAL, TORSION):
        model = FamilyModel(group, family, per_span)
        frequencies, vectors = model.modes(max_frequency_hz)
        values, slopes = model.nodal(vectors)
        for i, f in enumerate(frequencies):
            first = values[i][np.argmax(np.abs(values[i]) > 0.01 * np.abs(values[i]).max())]
            sign = 1.0 if first >= 0 else -1.0   # as the sines: rising from the group's start
            rows.append((float(f), family, i + 1, sign * values[i], sign * slopes[i]))
    return _tabulated(group, rows, group.nodes(per_span), "finite_element")


def _tabulated(group: BeamGroup, rows: list, nodes: np.ndarray, method: str) -> GroupModes:
    """GroupModes from rows (frequency, family, order, values, slopes), by frequency."""
    rows = sorted(rows, key=lambda r: r[0])
    n = len(nodes)
    column = list(zip(*rows)) if rows else [()] * 5
    return GroupModes(group=group, family=np.array(column[1], int), order=np.array(column[2], int),
                      frequency_hz=np.array(column[0], float), nodes=nodes,
                      values=np.array(column[3], float).reshape(len(rows), n),
                      slopes=np.array(column[4], float).reshape(len(rows), n), method=method)


def group_modes(group: BeamGroup, max_frequency_hz: float, method: str | None = None,
                per_span: int | None = None) -> GroupModes:
    """The modes of a beam group with natural frequencies up to ``max_frequency_hz``.

    Parameters
    ----------
    group : BeamGroup
    max_frequency_hz : float
        Highest natural frequency kept, Hz.
    method : {None, 'closed_form', 'finite_element'}
        None: closed form for a simply supported span on rigid supports, else finite elements.
    per_span : int, optional
        Elements (or tabulation intervals) per span; default
        :meth:`BeamGroup.elements_per_span`.
    """
    method = method or ("closed_form" if group.closed_form else "finite_element")
    if method == "closed_form" and not group.closed_form:
        raise ValueError("closed-form modes need one span on rigid supports")
    per_span = per_span or group.elements_per_span(max_frequency_hz)
    build = _closed_form if method == "closed_form" else _finite_element
    return build(group, max_frequency_hz, per_span)


def lowest_frequency_hz(group: BeamGroup, families: tuple = (VERTICAL, LATERAL, TORSION)) -> float:
    """The group's lowest natural frequency among ``families`` (default: of any family), Hz."""
    if group.closed_form:
        span = group.spans_m[0]
        first = {VERTICAL: lambda: bending_frequency_hz(1, span, *group.family_constants(VERTICAL)),
                 LATERAL: lambda: bending_frequency_hz(1, span, *group.family_constants(LATERAL)),
                 TORSION: lambda: torsion_frequency_hz(1, span, *group.family_constants(TORSION))}
        return float(min(first[f]() for f in families))
    lowest = np.inf
    for family in families:
        model = FamilyModel(group, family, per_span=16)
        eigenvalue = linalg.eigh(model.K, model.M, eigvals_only=True, subset_by_index=(0, 0))[0]
        lowest = min(lowest, np.sqrt(max(eigenvalue, 0.0)) / (2 * np.pi))
    return float(lowest)
