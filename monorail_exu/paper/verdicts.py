"""The study's six conclusions, each a rule that turns this project's numbers into a
verdict: ``agrees``, ``disagrees`` or ``partly``, with the numbers behind it.

Every rule takes plain mappings ``{speed_kmh: value}`` so that it can be checked on
hand-made numbers; :mod:`monorail_exu.paper.conclusions` feeds them from the runs.
"""
from __future__ import annotations

import math

AGREES, DISAGREES, PARTLY = "agrees", "disagrees", "partly"
#: Smallest rise of the vertical W (index units) that counts as a rise.
W_RISE_MIN = 0.05
#: Relative change of the line below which doubling a parameter "does not change" it.
LINE_CHANGE_MIN = 0.02
#: Relative change of the line within which a parameter "does not matter".
NO_EFFECT_BAND = 0.10
#: Relative tolerance of "the wavelength equals the rolling circumference".
WAVELENGTH_TOLERANCE = 0.01

CONCLUSIONS = {
    1: "(1) out-of-round raises the vertical W, especially at low speed",
    2: "(2) a heavier car body reduces the line",
    3: "(3) stiffer air springs reduce the line",
    4: "(4) the bogie mass does not matter",
    5: "(5) the line's wavelength equals the rolling circumference",
    6: "(6) damping matters less than stiffness",
}


def _speeds(values: dict) -> str:
    return ", ".join(f"{v:g} km/h" for v in sorted(values))


def _all_or_none(flags: list[bool]) -> str:
    return AGREES if all(flags) else DISAGREES if not any(flags) else PARTLY


def verdict_w_rise(rise: dict[float, float]) -> tuple[str, str]:
    """(1) "Out-of-round raises the vertical W, especially at low speed".

    ``rise`` is W with the runout minus W with round wheels (front floor, vertical) per
    speed. Agrees if W rises (by more than :data:`W_RISE_MIN`) at every speed and the
    rise is largest at the lowest speed; disagrees if it rises at no speed, or if the
    rise at the lowest speed is the smallest of all speeds; partly otherwise.
    """
    speeds = sorted(rise)
    rises = [rise[v] > W_RISE_MIN for v in speeds]
    largest = max(speeds, key=lambda v: rise[v])
    smallest = min(speeds, key=lambda v: rise[v])
    evidence = "W rise " + ", ".join(f"{rise[v]:+.2f} at {v:g}" for v in speeds) + f" km/h; largest at {largest:g}"
    if all(rises) and largest == speeds[0]:
        return AGREES, evidence
    if not any(rises) or smallest == speeds[0]:
        return DISAGREES, evidence
    return PARTLY, evidence


def verdict_reduces_line(relative: dict[float, float], what: str) -> tuple[str, str]:
    """(2), (3) "A larger <parameter> reduces the line".

    ``relative`` is the car-body floor line amplitude at v / C with the parameter
    doubled over the nominal one, per speed. Agrees if doubling lowers the line (by more
    than :data:`LINE_CHANGE_MIN`) at every speed, disagrees if it raises it (by more
    than that) at every speed, partly otherwise.
    """
    evidence = f"doubling {what}: line x " + ", ".join(f"{relative[v]:.2f} at {v:g}" for v in sorted(relative)) \
        + " km/h"
    if all(r < 1 - LINE_CHANGE_MIN for r in relative.values()):
        return AGREES, evidence
    if all(r > 1 + LINE_CHANGE_MIN for r in relative.values()):
        return DISAGREES, evidence
    return PARTLY, evidence


def verdict_no_effect(relative: dict[float, float], what: str) -> tuple[str, str]:
    """(4) "The bogie mass does not matter".

    ``relative`` as for :func:`verdict_reduces_line`. Agrees if doubling changes the
    line by at most :data:`NO_EFFECT_BAND` (10 %) at every speed, disagrees if by more
    at every speed, partly otherwise.
    """
    evidence = f"doubling {what}: line x " + ", ".join(f"{relative[v]:.2f} at {v:g}" for v in sorted(relative)) \
        + " km/h"
    return _all_or_none([abs(r - 1) <= NO_EFFECT_BAND for r in relative.values()]), evidence


def verdict_wavelength(wavelength_m: dict[float, float], circumference_m: float) -> tuple[str, str]:
    """(5) "The line's wavelength equals the rolling circumference".

    ``wavelength_m`` is v / f of the strongest line of the car-body floor's vertical
    spectrum in 2.5-12 Hz per speed (what the study measured, Table 3). Agrees if it is
    within :data:`WAVELENGTH_TOLERANCE` (1 %) of the rolling circumference at every
    speed, disagrees if at no speed, partly otherwise (the strongest line is then the
    track's or another mode's at some speeds).
    """
    evidence = "strongest line's wavelength " + ", ".join(
        f"{wavelength_m[v]:.3f} m at {v:g}" for v in sorted(wavelength_m)) + f" km/h; C = {circumference_m:.4f} m"
    return _all_or_none([abs(w / circumference_m - 1) <= WAVELENGTH_TOLERANCE
                         for w in wavelength_m.values()]), evidence


def verdict_damping_vs_stiffness(damping: dict[float, float], stiffness: dict[float, float]) -> tuple[str, str]:
    """(6) "The air-spring damping plays a lesser role than its stiffness".

    ``damping`` and ``stiffness`` are the line with the air spring's vertical damping
    (resp. stiffness) doubled over the nominal one, per speed; the size of an effect is
    ``|ln(ratio)|`` (a halving counts as much as a doubling). Agrees if the damping's
    effect is the smaller at every speed, disagrees if it is the larger at every speed,
    partly otherwise.
    """
    speeds = sorted(damping)
    evidence = "doubling c_s / k_s: line x " + ", ".join(
        f"{damping[v]:.2f} / {stiffness[v]:.2f} at {v:g}" for v in speeds) + " km/h"
    return _all_or_none([abs(math.log(damping[v])) < abs(math.log(stiffness[v])) for v in speeds]), evidence


def all_verdicts(rise: dict, scaling: dict, wavelength_m: dict, circumference_m: float) -> dict[int, tuple[str, str]]:
    """Every conclusion's (verdict, evidence) of one reading.

    Parameters
    ----------
    rise : dict
        speed -> W rise (see :func:`verdict_w_rise`).
    scaling : dict
        parameter key (``car_body.mass``, ``bogie.mass``, ``air_spring.vertical_stiffness``,
        ``air_spring.vertical_damping``) -> speed -> relative line at the doubled value.
    wavelength_m : dict
        speed -> wavelength of the strongest line, m.
    circumference_m : float
        Rolling circumference, m.
    """
    return {
        1: verdict_w_rise(rise),
        2: verdict_reduces_line(scaling["car_body.mass"], "the car-body mass"),
        3: verdict_reduces_line(scaling["air_spring.vertical_stiffness"], "k_s"),
        4: verdict_no_effect(scaling["bogie.mass"], "the bogie mass"),
        5: verdict_wavelength(wavelength_m, circumference_m),
        6: verdict_damping_vs_stiffness(scaling["air_spring.vertical_damping"],
                                        scaling["air_spring.vertical_stiffness"]),
    }
