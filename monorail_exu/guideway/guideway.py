"""The guideway: the chain of spans, its section, supports, damping, joints and mode limit.

The physics record behind a case's ``track.guideway`` (validated by
:mod:`monorail_exu.config.guideway`): everything else in this package takes it or its parts.
"""
from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from monorail_exu.guideway.beam import LATERAL, TORSION, VERTICAL, BeamGroup, Piers
from monorail_exu.guideway.joints import joint_features
from monorail_exu.guideway.modes import GroupModes, group_modes, lowest_frequency_hz
from monorail_exu.guideway.section import Section
from monorail_exu.guideway.spans import SpanChain

#: EN 1991-2:2003 §6.4.6.3.1, Table 6.6: lower limit of the damping ratio of prestressed
#: concrete spans, 1.0 + 0.07 (20 - L) % below 20 m, 1.0 % from 20 m.
EN1991_2_PRESTRESSED = (1.0, 0.07)


def en1991_2_damping_ratio(span_m: float) -> float:
    """Lower limit of the damping ratio of a prestressed-concrete span by EN 1991-2 Table 6.6.

    Examples
    --------
    >>> en1991_2_damping_ratio(22.0), round(en1991_2_damping_ratio(16.0), 4)
    (0.01, 0.0128)
    """
    base, per_m = EN1991_2_PRESTRESSED
    return 0.01 * (base + per_m * max(0.0, 20.0 - span_m))


@dataclass(frozen=True)
class Joints:
    """Finger-type expansion joints at every beam end: ``step_mm`` (beam ends alternately
    higher and lower by it) and ``gap_mm`` (the opening the tyre bridges)."""

    step_mm: float = 0.0
    gap_mm: float = 0.0


@dataclass(frozen=True)
class Guideway:
    """A flexible guideway.

    Attributes
    ----------
    chain : SpanChain
        Spans, supports and continuous groups along the track.
    section : Section
    damping_ratio : float
        Modal damping ratio of every mode.
    modes_up_to_hz : float
        Highest natural frequency kept, Hz.
    piers : Piers or None
        Flexible supports (None: rigid).
    joints : Joints or None
    """

    chain: SpanChain
    section: Section
    damping_ratio: float = 0.02
    modes_up_to_hz: float = 40.0
    piers: Piers | None = None
    joints: Joints | None = None

    def group(self, g: int) -> BeamGroup:
        """The beam of group g."""
        _, spans = self.chain.group_spans(g)
        return BeamGroup(spans, self.section, self.piers)

    def group_modes(self, g: int) -> GroupModes:
        """Modes of group g up to ``modes_up_to_hz`` (computed once per kind of group)."""
        return _modes(self.group(g), self.modes_up_to_hz)

    def distinct_groups(self) -> list[BeamGroup]:
        """Every kind of beam along the chain (one repetition of its pattern)."""
        m, size = len(self.chain.spans_m), self.chain.group_size
        repeat = np.lcm(m, size) // size
        return list(dict.fromkeys(self.group(g) for g in range(repeat)))

    def lowest_frequency_hz(self, families: tuple = (VERTICAL, LATERAL, TORSION)) -> float:
        """The lowest natural frequency of any beam of the chain among ``families`` (default all;
        ``(VERTICAL,)``: the first vertical bending mode), Hz."""
        return min(_lowest(group, tuple(families)) for group in self.distinct_groups())

    def joint_features(self, radius: float):
        """x -> (z, slope) of the joints under a tyre of ``radius`` (m), or None without joints."""
        if self.joints is None or (self.joints.step_mm == 0 and self.joints.gap_mm == 0):
            return None
        return joint_features(self.chain, self.joints.step_mm, self.joints.gap_mm, radius)

    def modes_between(self, x0: float, x1: float):
        """The modal basis of every group with a part in [x0, x1] (track positions, m)."""
        from monorail_exu.guideway.chain import ChainModes

        groups = self.chain.groups_between(x0, x1)
        return ChainModes(self, int(groups[0]), int(groups[-1]))


@functools.lru_cache(maxsize=64)
def _modes(group: BeamGroup, max_frequency_hz: float) -> GroupModes:
    return group_modes(group, max_frequency_hz)


@functools.lru_cache(maxsize=64)
def _lowest(group: BeamGroup, families: tuple) -> float:
    return lowest_frequency_hz(group, families)
