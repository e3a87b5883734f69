"""The ``track.guideway`` keys of a case: a flexible chain of track beams under the car.

Absent, the beam is rigid. Present, the keys describe the spans along the track, their
section (``section: <name>`` of a file in ``monorail_exu/data/sections/``, the six numbers
given one by one, or a named section with some of its numbers overridden), the supports,
the modal damping, the highest mode kept, flexible piers and expansion joints. The record
:meth:`GuidewaySection.to_guideway` turns them into the physics of
:mod:`monorail_exu.guideway`; :func:`guideway_problems` checks them against the vehicle.

The default modal damping ratio, 0.02, is a modelling value above the design lower limit
of EN 1991-2:2003 §6.4.6.3.1, Table 6.6, for prestressed-concrete spans
(1.0 + 0.07 (20 - L) % below 20 m, 1.0 % from 20 m;
:func:`monorail_exu.guideway.guideway.en1991_2_damping_ratio`), which a design check uses
to be safe (docs/references.md §15). Set ``damping_ratio`` to the EN value for a design check.
"""
from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, model_validator

from monorail_exu.config.schema import Strict
from monorail_exu.errors import CaseError

Positive = Annotated[float, Field(gt=0)]
NonNegative = Annotated[float, Field(ge=0)]

#: Shortest and longest span accepted, m: a straddle-monorail beam spans 10-40 m; a span
#: shorter than the bogie is refused against the vehicle (:func:`guideway_problems`).
MIN_SPAN_M, MAX_SPAN_M = 1.0, 200.0
#: Most continuous spans in one beam.
MAX_CONTINUOUS_SPANS = 10
#: Highest mode limit, Hz: the tyres' contact model describes the car to a few tens of Hz.
MAX_MODES_UP_TO_HZ = 200.0

SpanLength = Annotated[float, Field(ge=MIN_SPAN_M, le=MAX_SPAN_M)]


class PiersSection(Strict):
    """Flexible supports: at every support, bearings and pier head as one beam end sees them."""

    vertical_stiffness: Positive = Field(description="vertical stiffness of a support, N/m")
    lateral_stiffness: Positive = Field(description="lateral stiffness of a support at the shear centre, N/m")
    mass: NonNegative = Field(0.0, description="mass moving with the beam at a support (pier head, bearing), kg")


class JointsSection(Strict):
    """Finger-type expansion joints at every beam end, as a profile of the running surface."""

    step_mm: NonNegative = Field(0.0, description="height difference of neighbouring beam ends, mm (beams "
                                                  "alternately higher and lower by it)")
    gap_mm: NonNegative = Field(0.0, description="opening between the beam ends that the tyre bridges, mm")


class GuidewaySection(Strict):
    """``track.guideway``: the flexible chain of track beams."""

    span_m: SpanLength | None = Field(
        None, description="length of every span, m (give this or spans_m; a span shorter than the bogie's "
                          "wheelbase is refused)")
    spans_m: Annotated[list[SpanLength], Field(min_length=1, max_length=100)] | None = Field(
        None, description="span lengths repeated along the track, m (instead of span_m)")
    first_pier_m: float = Field(0.0, ge=-1e7, le=1e7,
                                description="track position of a support, m (supports repeat both ways from it)")
    support: Literal["simply_supported", "continuous"] = Field(
        "simply_supported", description="simply_supported: every span on its own; continuous: groups of "
                                        "continuous_spans spans bend as one beam over their intermediate supports")
    continuous_spans: Annotated[int, Field(ge=2, le=MAX_CONTINUOUS_SPANS)] | None = Field(
        None, description="spans per continuous beam (support: continuous; default 2)")
    section: str | None = Field(None, description="name of a section file of the package data "
                                                  "(e.g. chongqing-pc-22m); its numbers may be overridden below")
    mass_per_m: Positive | None = Field(None, description="mass per length, kg/m")
    vertical_bending_stiffness: Positive | None = Field(None, description="EI about the horizontal axis, N m^2")
    lateral_bending_stiffness: Positive | None = Field(None, description="EI about the vertical axis, N m^2")
    torsional_stiffness: Positive | None = Field(None, description="GJ, N m^2")
    torsional_inertia_per_m: Positive | None = Field(None, description="rho I_p about the shear centre, kg m")
    shear_centre_depth: NonNegative | None = Field(None, description="shear centre below the running surface, m")
    damping_ratio: Annotated[float, Field(ge=0, lt=1)] = Field(
        0.02, description="modal damping ratio of every mode (EN 1991-2 Table 6.6: at least 1 % for prestressed "
                          "concrete spans from 20 m, more below)")
    modes_up_to_hz: Annotated[float, Field(gt=0, le=MAX_MODES_UP_TO_HZ)] = Field(
        40.0, description="highest natural frequency of the modes kept, Hz (at least the beam's first mode); "
                          "50 keeps the 22 m Chongqing span's first torsion mode (42.6 Hz) and brings the "
                          "modal static deflection within 0.2 % of the influence line")
    piers: PiersSection | None = Field(None, description="flexible supports (absent: rigid)")
    joints: JointsSection | None = Field(
        None, description="expansion joints at every beam end, added to the driving tyres' inputs; step and gap "
                          "less than the driving tyre's radius")

    @model_validator(mode="after")
    def _consistent(self):
        if (self.span_m is None) == (self.spans_m is None):
            raise ValueError("give span_m (one length) or spans_m (a list), not both or neither")
        if self.support == "simply_supported" and self.continuous_spans is not None:
            raise ValueError("continuous_spans: needs support: continuous")
        if self.section is None:
            from monorail_exu.guideway.section import SECTION_KEYS

            missing = [key for key in SECTION_KEYS if getattr(self, key) is None]
            if missing:
                raise ValueError(f"give section: <name> or every section key (missing: {', '.join(missing)})")
        else:
            self.to_section()            # an unknown name is refused here, with its did-you-mean
        first = self.lowest_frequency_hz()
        if self.modes_up_to_hz < first:
            raise ValueError(f"modes_up_to_hz: {self.modes_up_to_hz:g} Hz is below the beam's first mode "
                             f"({first:.3g} Hz)")
        return self

    @property
    def span_list(self) -> tuple[float, ...]:
        """The repeated span lengths, m."""
        return (self.span_m,) if self.span_m is not None else tuple(self.spans_m)

    @property
    def group_size(self) -> int:
        """Spans per beam: 1 simply supported, else ``continuous_spans`` (default 2)."""
        return 1 if self.support == "simply_supported" else (self.continuous_spans or 2)

    def to_section(self):
        """The :class:`~monorail_exu.guideway.section.Section` these keys describe."""
        from monorail_exu.guideway.section import SECTION_KEYS, Section, load_section

        given = {key: getattr(self, key) for key in SECTION_KEYS if getattr(self, key) is not None}
        if self.section is None:
            return Section(**given)
        try:
            named = load_section(self.section, where="section")
        except CaseError as exc:
            raise ValueError(str(exc)) from None
        return named.replace(**given) if given else named

    def to_guideway(self):
        """The :class:`~monorail_exu.guideway.guideway.Guideway` these keys describe."""
        from monorail_exu.guideway.beam import Piers
        from monorail_exu.guideway.guideway import Guideway, Joints
        from monorail_exu.guideway.spans import SpanChain

        piers = None if self.piers is None else Piers(**self.piers.model_dump())
        joints = None if self.joints is None else Joints(**self.joints.model_dump())
        return Guideway(chain=SpanChain(self.span_list, self.first_pier_m, self.group_size),
                        section=self.to_section(), damping_ratio=self.damping_ratio,
                        modes_up_to_hz=self.modes_up_to_hz, piers=piers, joints=joints)

    def lowest_frequency_hz(self, vertical_only: bool = False) -> float:
        """The lowest natural frequency of any beam of the chain, Hz; ``vertical_only``: its first
        vertical bending mode."""
        from monorail_exu.guideway.beam import VERTICAL

        guideway = self.to_guideway()
        return guideway.lowest_frequency_hz((VERTICAL,)) if vertical_only else guideway.lowest_frequency_hz()


def guideway_problems(guideway: GuidewaySection, vehicle, where: str = "track.guideway") -> list[str]:
    """One line per key of ``track.guideway`` that does not fit the vehicle.

    Parameters
    ----------
    guideway : GuidewaySection
    vehicle : monorail_exu.config.vehicle.Vehicle
    where : str
        Prefix of every line (the case file and ``track.guideway``).

    Returns
    -------
    list of str
        Empty when the guideway fits: every span at least a bogie's longest wheelbase (a
        bogie's tyres then never stand on more than two spans), joints whose gap and step a
        driving tyre can roll over (less than its radius).
    """
    problems = []
    wheelbase = max(vehicle.driving_tyre.wheelbase, vehicle.guide_tyre.wheelbase)
    key = "span_m" if guideway.span_m is not None else "spans_m"
    shortest = min(guideway.span_list)
    if shortest < wheelbase:
        problems.append(f"{where}.{key}: a span of {shortest:g} m is shorter than the bogie's wheelbase "
                        f"({wheelbase:g} m)")
    radius = vehicle.driving_tyre.radius
    if guideway.joints is not None:
        for name in ("gap_mm", "step_mm"):
            value = getattr(guideway.joints, name)
            if value * 1e-3 >= radius:
                problems.append(f"{where}.joints.{name}: {value:g} mm is not less than the driving tyre's "
                                f"radius ({radius * 1e3:g} mm)")
    return problems


def check_against_vehicle(guideway: GuidewaySection, vehicle, where: str = "track.guideway") -> None:
    """Raise :class:`CaseError` listing every problem of :func:`guideway_problems`."""
    problems = guideway_problems(guideway, vehicle, where)
    if problems:
        raise CaseError("\n".join(problems))


def guideway_run_bytes(guideway: GuidewaySection | None, run, vehicle, steps: float, samples: float) -> float:
    """What a flexible guideway adds to one run's memory at the case's fastest speed, bytes.

    Parameters
    ----------
    guideway : GuidewaySection or None
        None: a rigid beam (0 bytes).
    run : RunSection
        The case's ``run`` (speeds or profile, run-in and record, s).
    vehicle : Vehicle
    steps, samples : float
        The run's solver steps and output samples.
    """
    if guideway is None:
        return 0.0
    from monorail_exu.guideway.coupling import guideway_memory_bytes

    fastest = max(run.speeds_kmh) if run.speeds_kmh else max(v for _, v in run.speed_profile)
    distance = fastest / 3.6 * (run.run_in_s + run.duration_s + 1.0) + vehicle.car_body.length
    return guideway_memory_bytes(guideway.to_guideway(), distance, steps, samples)
