"""Vehicle parameter sets: schema, named vehicles, overrides and scalings.

A vehicle is a named, documented parameter set in a YAML file (SI units; axes x
forward, y left, z up, the running surface at z = 0, x = 0 at mid-car). The
default vehicle ``chongqing-l2`` carries the reference data sheet of a Chongqing
straddle-type monorail car; shipped as ``monorail_exu/data/vehicles/chongqing-l2.yaml``.

Keys the model needs beyond the data sheet have documented defaults here.
"""
from __future__ import annotations

import copy
import math
from importlib import resources
from pathlib import Path
from typing import Annotated, Literal

from pydantic import Field, field_validator, model_validator

from monorail_exu.config.keys import lookup, model_has_key, set_key
from monorail_exu.config.schema import Strict, read_yaml, validate_model
from monorail_exu.errors import CaseError

Positive = Annotated[float, Field(gt=0)]
NonNegative = Annotated[float, Field(ge=0)]
Vec3 = tuple[float, float, float]
PositiveVec3 = tuple[Positive, Positive, Positive]

SENSOR_NAMES = ("carbody_front", "carbody_rear", "carbody_centre", "bogie_front", "bogie_rear")

#: The three tyre kinds: vehicle section -> its radial stiffness key.
TYRE_STIFFNESS_KEYS = {"driving_tyre": "vertical_stiffness", "guide_tyre": "radial_stiffness",
                       "stabilizing_tyre": "radial_stiffness"}

#: Largest plausible static deflection of a tyre as a share of its unloaded radius. The
#: model's tyre is a radial spring acting at one contact point, rolling on R - delta0; its
#: contact patch is about 2 sqrt(2 R delta0) long, 1.4 R at a quarter of the radius, where
#: a point contact no longer describes it (and a real tyre's section, about 0.4 R high,
#: would be more than half compressed). The reference car runs at 5.9 %; a car body of
#: twice its mass at 9.9 %.
PLAUSIBLE_DEFLECTION_SHARE = 0.25

#: Bounds of the surge reservoir's parameters (the reasons in their field descriptions).
MAX_RESERVOIR_STIFFNESS_RATIO = 10.0
MIN_LOSS_FREQUENCY_HZ = 0.1
MAX_LOSS_FREQUENCY_HZ = 20.0


def _friction(value):
    lo, hi = value
    if not 0 < lo <= hi:
        raise ValueError("friction must be [U_min, U_max] with 0 < U_min <= U_max")
    return value


class Bending(Strict):
    """First vertical bending mode of the car body (free-free uniform beam shape).

    ``modal_mass`` (kg, optional; default: a quarter of the car-body mass, the uniform
    beam's modal mass with the mode normalised to 1 at the car ends).
    """

    enabled: bool = False
    frequency_hz: Positive = 9.0
    damping_ratio: NonNegative = 0.02
    modal_mass: Positive | None = None


class CarBody(Strict):
    mass: Positive
    inertia: PositiveVec3
    cog_height: float
    length: Positive
    floor_height: float
    bending: Bending = Bending()


class Bogie(Strict):
    """Bogie frames; ``count: 1`` is the one-bogie test rig (one bogie at x = 0
    under the car body's share given in the file)."""

    count: Literal[1, 2] = 2
    spacing: Positive
    mass: Positive
    inertia: PositiveVec3
    cog_height: float


class Reservoir(Strict):
    """The surge reservoir of ``air_spring.model: reservoir`` (see
    :mod:`monorail_exu.model.air_spring`); defaults are assumptions, see docs/references.md."""

    stiffness_ratio: float = Field(
        2.0, gt=1.0, le=MAX_RESERVOIR_STIFFNESS_RATIO,
        description="k_inf / k_0: vertical stiffness with the orifice closed (high frequency) over the static "
                    "vertical_stiffness, dimensionless, > 1 and at most 10: closing the orifice leaves only the "
                    "bellows' volume V_b compressed instead of V_b + V_r, which raises the volume stiffness by "
                    "(V_b + V_r) / V_b: 2-4.6 for the reservoirs of rail air springs (1-3.6 times the bellows, "
                    "docs/references.md section 6); 10 would take a reservoir nine times the bellows")
    max_loss_frequency_hz: float = Field(
        1.5, ge=MIN_LOSS_FREQUENCY_HZ, le=MAX_LOSS_FREQUENCY_HZ,
        description="frequency of the largest loss angle of the air spring's dynamic stiffness, Hz, 0.1-20: the "
                    "orifice is tuned to the car body's bounce (1-2 Hz); below 0.1 Hz it would be closed and above "
                    "20 Hz open over the whole band the model describes, and the branch's internal coordinate "
                    "(mass c_o / (2 pi 20 kHz), growing as 1 / f) would no longer be small against the bodies")


class AirSpring(Strict):
    """Secondary suspension, per spring.

    ``model: kelvin_voigt`` (default): vertical_stiffness in parallel with
    vertical_damping. ``model: reservoir``: vertical_stiffness (the static stiffness)
    and vertical_damping in parallel with a reservoir branch, a volume stiffness in
    series with an orifice damper (one internal coordinate per spring).
    """

    model: Literal["kelvin_voigt", "reservoir"] = Field(
        "kelvin_voigt", description="vertical air-spring element: kelvin_voigt (spring and damper in parallel) or "
                                    "reservoir (three-element model with a surge reservoir)")
    reservoir: Reservoir = Field(default_factory=Reservoir,
                                 description="surge reservoir parameters (used with model: reservoir)")
    per_bogie: Literal[2] = 2
    lateral_spacing: Positive
    height: float
    vertical_stiffness: Positive
    lateral_stiffness: Positive
    longitudinal_stiffness: NonNegative
    vertical_damping: NonNegative
    lateral_damping: NonNegative
    longitudinal_damping: NonNegative


class TractionLink(Strict):
    height: float
    longitudinal_stiffness: Positive
    longitudinal_damping: NonNegative


class RubberTyre(Strict):
    """What every tyre has: its unloaded radius and the Fiala slip parameters."""

    radius: Positive
    cornering_stiffness: NonNegative
    friction: tuple[Positive, Positive]
    relaxation_length: NonNegative = Field(
        0.0, description="Relaxation length sigma of the slip forces, m: first order (sigma / v) dF/dt + F = F_steady "
                         "on the slip (lateral and, for a driving tyre, longitudinal); 0: no lag")
    low_speed_relaxation_length: Positive = Field(
        0.25, description="relaxation length the tyre has at least in a run at varying speed that goes below the "
                          "vehicle's lowest speed (speed_range_kmh), m: its slip then has the relaxation form, "
                          "finite at standstill (the contact stiffness C / sigma)")

    _check_friction = field_validator("friction")(classmethod(lambda cls, v: _friction(v)))


class DrivingTyre(RubberTyre):
    """Driving tyres on the top of the beam: 2 axles x 2 tyres per bogie."""

    per_bogie: Literal[4] = 4
    wheelbase: Positive
    lateral_spacing: Positive
    vertical_stiffness: Positive
    vertical_damping: NonNegative
    spin_inertia: Positive
    slip_stiffness: NonNegative
    effective_radius_gain: NonNegative = Field(
        1.0, description="dR_e/d(delta), dimensionless: how the effective rolling radius follows the dynamic "
                         "deflection, R_e = R(theta) - delta0 - gain (delta - delta0); 1: the hub-to-contact distance")
    independent_wheels: bool = Field(
        False, description="false: the two driving tyres of an axle are on one shaft and share one spin (a worn "
                           "tyre scrubs against its neighbour, and in a curve the inner tyre, on the shorter path, "
                           "drives and the outer one brakes); true: every driving tyre spins on its own")


class SideTyre(RubberTyre):
    """A tyre pressing on a side of the beam (vertical axis): guide or stabilizing."""

    depth: float
    radial_stiffness: Positive
    radial_damping: NonNegative
    preload: NonNegative


class GuideTyre(SideTyre):
    """Guide tyres on the upper sides of the beam, two each side."""

    per_bogie: Literal[4] = 4
    wheelbase: Positive


class StabilizingTyre(SideTyre):
    """Stabilizing tyres on the lower sides of the beam, one each side at the bogie centre."""

    per_bogie: Literal[2] = 2


class RunningResistance(Strict):
    """The running resistance of a run at varying speed (see :mod:`monorail_exu.model.resistance`):
    rolling resistance of every tyre plus the car's aerodynamic drag; defaults and their sources
    in docs/references.md."""

    rolling_coefficient: NonNegative = Field(
        0.01, description="rolling resistance coefficient c_rr of every tyre, dimensionless: the resistance "
                          "c_rr times the tyre's normal force (rubber on concrete about 0.006-0.015)")
    drag_area: NonNegative = Field(
        8.0, description="aerodynamic drag area C_D A of the car, m^2 (drag 0.5 rho C_D A v^2 on the car body)")
    air_density: Positive = Field(1.2, description="density of the air, kg/m^3")


class Coupler(Strict):
    """The coupler between two cars of a train (:mod:`monorail_exu.model.train`): a spring-damper per axis
    between the two car bodies' ends, at the middle of the gap between them; defaults and their
    derivations in docs/references.md section 16 (estimates, not data-sheet values)."""

    gap: Positive = Field(
        0.4, description="gap between the car bodies of two coupled cars, m: the default car spacing (centre to "
                         "centre) is car_body.length plus this (15.9 m for the reference car)")
    height: float = Field(0.9, description="height of the coupler above the running surface, m")
    longitudinal_stiffness: NonNegative = Field(
        1.0e7, description="stiffness of the draft gear along the train, N/m")
    longitudinal_damping: NonNegative = Field(
        8.0e4, description="damping of the draft gear along the train, N s/m")
    lateral_stiffness: NonNegative = Field(
        2.0e5, description="lateral stiffness between the car ends (the coupler bar's centring), N/m")
    lateral_damping: NonNegative = Field(1.0e4, description="lateral damping between the car ends, N s/m")
    vertical_stiffness: NonNegative = Field(
        2.0e5, description="vertical stiffness between the car ends (the coupler bar's support), N/m")
    vertical_damping: NonNegative = Field(1.0e4, description="vertical damping between the car ends, N s/m")
    slack_mm: NonNegative = Field(
        0.0, description="free play of the draft gear along the train, mm: no longitudinal force while the two "
                         "ends' relative displacement is within +-slack/2")


class TrackBeam(Strict):
    width: Positive
    height: Positive
    span: Positive


class Vehicle(Strict):
    """A complete vehicle parameter set (see the module docstring for the frame).

    ``mean_position_restraint_hz`` is the one key beyond the data sheet: the
    frequency (Hz) of a very soft restraint of the car body's mean longitudinal
    position and of each driving tyre's spin angle in the moving frame. It keeps the
    static problem regular; at 0.005 Hz it is far below any vibration of interest,
    so the car is effectively free in surge.
    """

    name: str
    description: str = ""
    gravity: Positive
    speed_range_kmh: tuple[Positive, Positive]
    min_curve_radius_m: Positive = Field(
        100.0, description="smallest horizontal curve radius the car may run on, m (a data-sheet value; a case's "
                           "track.route is refused below it)")
    car_body: CarBody
    bogie: Bogie
    sensors: dict[str, Vec3]
    air_spring: AirSpring
    traction_link: TractionLink
    driving_tyre: DrivingTyre
    guide_tyre: GuideTyre
    stabilizing_tyre: StabilizingTyre
    track_beam: TrackBeam
    running_resistance: RunningResistance = Field(default_factory=RunningResistance)
    coupler: Coupler = Field(default_factory=Coupler)
    mean_position_restraint_hz: Annotated[float, Field(gt=0, le=0.1)] = 0.005

    @field_validator("sensors")
    @classmethod
    def _sensor_names(cls, value):
        for key in value:
            if key not in SENSOR_NAMES:
                raise ValueError(f"sensor '{key}' is not one of {', '.join(SENSOR_NAMES)}")
        return value

    @model_validator(mode="after")
    def _speed_range(self):
        lo, hi = self.speed_range_kmh
        if lo >= hi:
            raise ValueError("speed_range_kmh must be [lowest, highest] with lowest < highest")
        if self.bogie.count == 1 and any(k.endswith("_rear") for k in self.sensors):
            raise ValueError("a one-bogie vehicle (bogie.count: 1) has no rear sensors")
        return self

    # -- derived quantities used by the model and the tests --------------------------
    @property
    def total_mass(self) -> float:
        """Car body plus all bogies, kg."""
        return self.car_body.mass + self.bogie.count * self.bogie.mass

    @property
    def driving_tyre_load(self) -> float:
        """Static vertical load of one driving tyre, N (symmetric car)."""
        n = self.bogie.count * self.driving_tyre.per_bogie
        return self.total_mass * self.gravity / n

    @property
    def static_tyre_deflection(self) -> float:
        """Static radial deflection of a driving tyre, m."""
        return self.static_deflection("driving_tyre")

    @property
    def rolling_radius(self) -> float:
        """Loaded rolling radius R0 - static deflection, m."""
        return self.driving_tyre.radius - self.static_tyre_deflection

    @property
    def rolling_circumference(self) -> float:
        """2 pi times the loaded rolling radius, m."""
        return 2 * math.pi * self.rolling_radius

    def static_tyre_load(self, tyre: str) -> float:
        """Static normal force of one tyre of a kind (a key of :data:`TYRE_STIFFNESS_KEYS`), N.

        Driving tyres carry the car's weight (:attr:`driving_tyre_load`); guide and
        stabilizing tyres their ``preload``.
        """
        return self.driving_tyre_load if tyre == "driving_tyre" else getattr(self, tyre).preload

    def static_deflection(self, tyre: str) -> float:
        """Static radial deflection of one tyre of a kind under its static load, m."""
        return self.static_tyre_load(tyre) / getattr(getattr(self, tyre), TYRE_STIFFNESS_KEYS[tyre])


def check_tyre_statics(vehicle: Vehicle, source: str) -> None:
    """Refuse a vehicle whose tyres cannot carry their static loads.

    Parameters
    ----------
    vehicle : Vehicle
        A validated vehicle.
    source : str
        Where it comes from (file, and the vehicle of a case), for the messages.

    Raises
    ------
    CaseError
        One line per tyre kind whose static deflection (static load / radial
        stiffness) reaches its unloaded radius: its loaded (rolling) radius, and for a
        driving tyre the rolling circumference, would be zero or negative.

    Notes
    -----
    A static deflection outside the plausible range (above
    :data:`PLAUSIBLE_DEFLECTION_SHARE` of the radius, among others) is a warning of
    :func:`monorail_exu.config.plausibility.vehicle_slips`, logged where a user's file is
    read (``load_case``, ``validate``).
    """
    problems = []
    for tyre, stiffness_key in TYRE_STIFFNESS_KEYS.items():
        spec = getattr(vehicle, tyre)
        load, deflection = vehicle.static_tyre_load(tyre), vehicle.static_deflection(tyre)
        if deflection < spec.radius:
            continue
        origin = ("the car's weight on its driving tyres" if tyre == "driving_tyre" else f"{tyre}.preload")
        what = (f"static deflection {deflection:.4g} m under the static load {load / 1e3:.1f} kN ({origin}; "
                f"{stiffness_key} {getattr(spec, stiffness_key):.4g} N/m)")
        consequence = (f"the rolling circumference would be {2 * math.pi * (spec.radius - deflection):.4g} m"
                       if tyre == "driving_tyre" else
                       f"the loaded radius would be {spec.radius - deflection:.4g} m")
        problems.append(f"{source}: {tyre}.{stiffness_key}: {what} reaches the tyre's radius "
                        f"{spec.radius:g} m: {consequence}")
    if problems:
        raise CaseError("\n".join(problems))


def vehicle_label(ref: str, path: Path, source: str | None, changed: bool) -> str:
    """How messages name a vehicle: its file, or, with overrides or scalings, the case
    that changes it and the vehicle's name (``case.yaml (vehicle chongqing-l2)``)."""
    return f"{source or path} (vehicle {ref})" if changed else str(path)


def known_vehicles() -> dict[str, Path]:
    """Names of the vehicles shipped with the package and their files."""
    folder = resources.files("monorail_exu") / "data" / "vehicles"
    return {Path(str(p)).stem: Path(str(p)) for p in folder.iterdir() if str(p).endswith(".yaml")}


def resolve_vehicle_source(ref: str, relative_to: Path | None = None, source: str = "vehicle") -> Path:
    """The file of a vehicle given by name or by path (relative to the case file)."""
    looks_like_path = ref.endswith((".yaml", ".yml")) or "/" in ref or "\\" in ref
    if looks_like_path:
        path = Path(ref)
        if not path.is_absolute() and relative_to is not None:
            path = relative_to / path
        if not path.exists():
            raise CaseError(f"{source}: vehicle file '{ref}' not found")
        return path
    known = known_vehicles()
    if ref not in known:
        raise CaseError(f"{source}: unknown vehicle '{ref}' (known vehicles: {', '.join(sorted(known))})")
    return known[ref]


def vehicle_data(ref: str, relative_to: Path | None = None, source: str = "vehicle") -> tuple[dict, Path]:
    """Raw mapping of a vehicle file and its path."""
    path = resolve_vehicle_source(ref, relative_to, source)
    return read_yaml(path), path


def apply_overrides(data: dict, overrides: dict, source: str) -> dict:
    """Copy of ``data`` with dotted keys replaced (``air_spring.vertical_stiffness``).

    Keys follow :mod:`monorail_exu.config.keys` (list entries by index,
    ``car_body.inertia[0]``). A key the file leaves at its schema default
    (``car_body.bending.modal_mass``) may be set too; anything else unknown is
    refused with a did-you-mean suggestion.
    """
    out = copy.deepcopy(data)
    for key, value in (overrides or {}).items():
        set_key(out, key, value, f"{source}: overrides.{key}", create=model_has_key(Vehicle, key))
    return out


def apply_scale(data: dict, scale: dict, source: str) -> dict:
    """Copy of ``data`` with dotted keys multiplied by factors (lists elementwise).

    Keys follow :mod:`monorail_exu.config.keys`; they must exist in ``data``.
    """
    out = copy.deepcopy(data)
    for key, factor in (scale or {}).items():
        if isinstance(factor, bool) or not isinstance(factor, (int, float)) or factor <= 0:
            raise CaseError(f"{source}: scale.{key}: factor must be a positive number (got {factor!r})")
        value = lookup(out, key, f"{source}: scale.{key}")
        if isinstance(value, bool) or not (
            isinstance(value, (int, float))
            or (isinstance(value, list) and all(isinstance(v, (int, float)) for v in value))
        ):
            raise CaseError(f"{source}: scale.{key}: only numbers can be scaled (value is {value!r})")
        scaled = [v * factor for v in value] if isinstance(value, list) else value * factor
        set_key(out, key, scaled, f"{source}: scale.{key}")
    return out


def load_vehicle(ref: str = "chongqing-l2", overrides: dict | None = None, scale: dict | None = None,
                 relative_to: Path | None = None, source: str | None = None) -> Vehicle:
    """Load a vehicle by name or path, apply dotted overrides and scalings, validate.

    Parameters
    ----------
    ref : str
        A known vehicle name (see :func:`known_vehicles`) or a YAML path.
    overrides : dict, optional
        Dotted key -> new value, e.g. ``{"air_spring.vertical_stiffness": 4.5e5}``.
    scale : dict, optional
        Dotted key -> factor, e.g. ``{"car_body.mass": 1.5}``.

    Raises
    ------
    CaseError
        One line per problem, naming the file and the key, also for tyres that cannot
        carry their static loads (:func:`check_tyre_statics`).

    Examples
    --------
    >>> v = load_vehicle("chongqing-l2")
    >>> round(v.static_tyre_deflection, 4), round(v.rolling_radius, 4)
    (0.0296, 0.4734)
    """
    data, path = vehicle_data(ref, relative_to, source or "vehicle")
    where = source or str(path)
    data = apply_overrides(data, overrides or {}, where)
    data = apply_scale(data, scale or {}, where)
    label = vehicle_label(ref, path, source, bool(overrides or scale))
    vehicle = validate_model(Vehicle, data, label)
    check_tyre_statics(vehicle, label)
    return vehicle
