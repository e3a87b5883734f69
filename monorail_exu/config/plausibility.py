"""User slips: values that validate but are almost certainly not what the user meant.

Nothing here refuses anything; each finding is one line for a ``warning:`` on the command
line, naming the file and the key:

- a vehicle value more than :data:`REFERENCE_FACTOR` times off the reference data sheet's
  (the package's ``chongqing-l2.yaml``; every numeric leaf of the resolved vehicle, its
  ``overrides`` and ``scale`` applied, except the sensor coordinates and zeros): an
  air-spring stiffness of 450 for 450000 N/m, a car-body mass of 25 for 25 t;
- a static deflection outside its plausible range: an air spring's
  (:data:`AIR_SPRING_DEFLECTION_M`), a driving, guide or stabilizing tyre's
  (:data:`TYRE_DEFLECTION_SHARE` of its radius);
- a wheel out-of-round ``amplitude_mm`` below :data:`SMALL_AMPLITUDE_MM` (a value given
  in metres: 0.006 for 6 mm).

:func:`case_slips` is what ``load_case`` logs (once per case file and ``--set``), and
``load_study`` for each of a study's variants where it adds a slip to its base case's
(:func:`monorail_exu.studies.spec.variant_slips`; the diagnosis's own variants are not checked);
:func:`vehicle_slips` is what ``validate`` logs for a vehicle file.
"""
from __future__ import annotations

import math
from functools import lru_cache
from typing import TYPE_CHECKING, Any

from monorail_exu.config.keys import format_key
from monorail_exu.config.vehicle import PLAUSIBLE_DEFLECTION_SHARE, TYRE_STIFFNESS_KEYS, Vehicle, load_vehicle

if TYPE_CHECKING:   # pragma: no cover
    from monorail_exu.config.case import Case

__all__ = ["AIR_SPRING_DEFLECTION_M", "REFERENCE_FACTOR", "REFERENCE_VEHICLE", "SMALL_AMPLITUDE_MM",
           "TYRE_DEFLECTION_SHARE", "case_slips", "vehicle_slips"]

#: The reference data sheet every vehicle is compared with.
REFERENCE_VEHICLE = "chongqing-l2"
#: A value this many times larger or smaller than the reference's warns.
REFERENCE_FACTOR = 10.0
#: Vehicle sections not compared: coordinates, where 0.3 against 4.8 is a choice, not a slip.
_NOT_COMPARED = ("sensors",)
#: Plausible static deflection of an air spring under the car body's weight, m. The car
#: body's bounce on its air springs alone is f = sqrt(g / d) / (2 pi): 3.5 Hz at 0.02 m,
#: 0.5 Hz at 1 m, where rail vehicles have 0.8-1.5 Hz (the reference car 0.14 m, 1.3 Hz;
#: a tenth of the car-body mass or five times the stiffness still lie inside).
AIR_SPRING_DEFLECTION_M = (0.02, 1.0)
#: Plausible static deflection of a tyre as a share of its unloaded radius (driving tyres
#: under the car's weight, side tyres under their preload). The reference car's tyres sit at
#: 5.9 % (driving) and 1.4 % (side tyres at 5 kN); below 0.5 %, three times under the lowest,
#: lies a stiffness given in N/mm or a load in kN (1000 times off); above 25 % see
#: :data:`~monorail_exu.config.vehicle.PLAUSIBLE_DEFLECTION_SHARE`.
TYRE_DEFLECTION_SHARE = (0.005, PLAUSIBLE_DEFLECTION_SHARE)
#: Wheel out-of-round amplitudes below this, mm, warn: 20 um is finer than any rubber tyre
#: is made round (its radial run-out as made is a few tenths of a mm), while a value meant in
#: metres (0.006 for 6 mm) lies there.
SMALL_AMPLITUDE_MM = 0.02


@lru_cache(maxsize=1)
def _reference() -> dict:
    return load_vehicle(REFERENCE_VEHICLE).model_dump()


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _leaves(data: Any, prefix: tuple = ()):
    """(key parts, value) of every numeric leaf of nested mappings and lists."""
    if isinstance(data, dict):
        for k, v in data.items():
            yield from _leaves(v, (*prefix, k))
    elif isinstance(data, (list, tuple)):
        for i, v in enumerate(data):
            yield from _leaves(v, (*prefix, i))
    elif _is_number(data):
        yield prefix, float(data)


def _reference_value(parts: tuple) -> float | None:
    node: Any = _reference()
    for part in parts:
        try:
            node = node[part]
        except (KeyError, IndexError, TypeError):
            return None
    return float(node) if _is_number(node) else None


def _times(ratio: float) -> str:
    """``12.5 times`` or ``1/1,000 of``."""
    factor = ratio if ratio >= 1 else 1 / ratio
    text = f"{factor:.3g}" if factor < 100 else f"{factor:,.0f}"
    return f"{text} times" if ratio >= 1 else f"1/{text} of"


def _reference_slips(vehicle: Vehicle, label: str) -> list[str]:
    lines = []
    for parts, value in _leaves(vehicle.model_dump()):
        if parts[0] in _NOT_COMPARED:
            continue
        ref = _reference_value(parts)
        if ref is None or value == 0.0 or ref == 0.0:
            continue
        ratio = abs(value) / abs(ref)
        if not 1.0 / REFERENCE_FACTOR <= ratio <= REFERENCE_FACTOR:
            lines.append(f"{label}: {format_key(parts)}: {value:g} is {_times(ratio)} the reference data sheet's "
                         f"{ref:g} ({REFERENCE_VEHICLE}), more than {REFERENCE_FACTOR:g}x off: a unit slip?")
    return lines


def _deflection_slips(vehicle: Vehicle, label: str) -> list[str]:
    lines = []
    air = vehicle.air_spring
    load = vehicle.car_body.mass * vehicle.gravity / (vehicle.bogie.count * air.per_bogie)
    deflection = load / air.vertical_stiffness
    lo, hi = AIR_SPRING_DEFLECTION_M
    if not lo <= deflection <= hi:
        bounce = math.sqrt(vehicle.gravity / deflection) / (2 * math.pi)
        lines.append(f"{label}: air_spring.vertical_stiffness: static deflection {deflection:.4g} m under the car "
                     f"body's weight ({load / 1e3:.4g} kN a spring; a car-body bounce of {bounce:.3g} Hz) is outside "
                     f"the plausible {lo:g}-{hi:g} m (0.5-3.5 Hz)")
    for tyre, stiffness_key in TYRE_STIFFNESS_KEYS.items():
        spec = getattr(vehicle, tyre)
        load, deflection = vehicle.static_tyre_load(tyre), vehicle.static_deflection(tyre)
        share = deflection / spec.radius
        lo, hi = TYRE_DEFLECTION_SHARE
        if deflection == 0.0 or lo <= share <= hi or share >= 1.0:   # no preload; fine; refused
            continue
        origin = "the car's weight on its driving tyres" if tyre == "driving_tyre" else f"{tyre}.preload"
        what = (f"static deflection {deflection:.4g} m under the static load {load / 1e3:.1f} kN ({origin}; "
                f"{stiffness_key} {getattr(spec, stiffness_key):.4g} N/m)")
        if share > hi:
            lines.append(f"{label}: {tyre}.{stiffness_key}: {what} is {100 * share:.0f} % of the tyre's radius "
                         f"{spec.radius:g} m (more than {100 * hi:.0f} %: not a plausible tyre deflection, and beyond "
                         "what the point-contact tyre model describes)")
        else:
            lines.append(f"{label}: {tyre}.{stiffness_key}: {what} is {100 * share:.2g} % of the tyre's radius "
                         f"{spec.radius:g} m (less than {100 * lo:g} %: a stiffness or a load off by a unit?)")
    return lines


def vehicle_slips(vehicle: Vehicle, label: str) -> list[str]:
    """The slips of a vehicle, one line each (``label: key: ...``).

    Parameters
    ----------
    vehicle : Vehicle
        A validated vehicle (overrides and scale applied).
    label : str
        Where it comes from: its file, or the case and its vehicle (``case.yaml (vehicle
        chongqing-l2)``).
    """
    return _reference_slips(vehicle, label) + _deflection_slips(vehicle, label)


def case_slips(case: Case) -> list[str]:
    """The slips of a case: its vehicle's (:func:`vehicle_slips`) and its wheels'."""
    lines = vehicle_slips(case.vehicle, case.vehicle_label)
    for i, defect in enumerate(case.wheels.out_of_round):
        a = defect.amplitude_mm
        if 0.0 < a < SMALL_AMPLITUDE_MM:
            lines.append(f"{case.source}: wheels.out_of_round[{i}].amplitude_mm: {a:g} mm is below "
                         f"{SMALL_AMPLITUDE_MM:g} mm, finer than a rubber tyre is made round; did you mean "
                         f"{a * 1e3:g} mm (the value given in metres)?")
    return lines
