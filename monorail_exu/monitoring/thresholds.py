"""Default thresholds of the fleet monitor, derived from ride comfort with the toolkit's model.

The watch and alarm thresholds are eccentricities (order-1 in-phase equivalent runout of
one bogie's driving tyres, mm) at which the car body's ride comfort reaches a grade limit
of GB 5599-85 (:func:`~monorail_exu.analysis.sperling.sperling_grade`):

- the car is the vehicle's linear model (:func:`~monorail_exu.linear.path.linear_run_metrics`)
  over the diagnosis's baseline track (modified FRA class 6, wavelengths 0.5-10 m), one
  bogie's four driving tyres out of round in phase by ``e``, the other round;
- its vertical Sperling index is the expected GB 5599 index of the worst car-body floor
  channel (``carbody_*_z``) at the worst speed of the vehicle's service range
  (``speed_range_kmh``, every :data:`SPEED_STEP_KMH` km/h), and the worse of the two bogies;
- ``watch_mm`` is the ``e`` at which that index reaches :data:`WATCH_SPERLING` (2.5, the
  upper limit of "excellent"); ``alarm_mm`` the ``e`` at which it reaches
  :data:`ALARM_SPERLING` (2.75, the upper limit of "good").

Known answer (chongqing-l2, see ``tests/unit/test_monitor_thresholds.py``): with round
tyres the worst index is about 1.7; 1 mm on the front bogie raises it to about 2.6 at
60 km/h, so the watch threshold lies below 1 mm.
"""
from __future__ import annotations

import numpy as np

#: Sperling grade limits (GB 5599-85): the upper limit of "excellent" and of "good".
WATCH_SPERLING = 2.5
ALARM_SPERLING = 2.75
#: Speed step over the service range, km/h.
SPEED_STEP_KMH = 5.0
#: Eccentricity bracket of the search and its tolerance, mm.
SEARCH_MM = (0.0, 20.0)
TOLERANCE_MM = 0.005


def _case(vehicle: str, bogie: str, e_mm: float):
    from monorail_exu.config.case import Case

    data = {"format": "monorail-case/1", "name": f"{vehicle} comfort threshold", "vehicle": vehicle,
            "track": {"class": 6, "wavelength_band_m": [0.5, 10.0], "scale": 1.0},
            "run": {"speeds_kmh": [60.0], "duration_s": 30.0, "sample_rate_hz": 200.0}}
    if e_mm > 0:
        data["wheels"] = {"out_of_round": [{"tyres": f"bogie_{bogie}", "order": 1, "amplitude_mm": float(e_mm),
                                            "phase": "in_phase"}]}
    return Case.from_dict(data, f"{vehicle} comfort threshold")


def worst_sperling(vehicle: str, bogie: str, e_mm: float) -> tuple[float, float]:
    """``(index, speed)``: the worst car-body vertical Sperling index over the service speeds.

    Parameters
    ----------
    vehicle : str
        Vehicle name (``chongqing-l2``).
    bogie : str
        ``front`` or ``rear``: the bogie whose driving tyres are out of round.
    e_mm : float
        In-phase eccentricity of its four driving tyres, mm.
    """
    from monorail_exu.linear.path import linear_run_metrics

    case = _case(vehicle, bogie, e_mm)
    lo, hi = case.vehicle.speed_range_kmh
    best = (-np.inf, lo)
    for v in np.arange(lo, hi + 1e-9, SPEED_STEP_KMH):
        m = linear_run_metrics(case, float(v))
        w = max(x for k, x in m.items() if k.startswith("carbody_") and k.endswith("_z.sperling"))
        if w > best[0]:
            best = (float(w), float(v))
    return best


def eccentricity_at(vehicle: str, sperling: float) -> tuple[float, float, str]:
    """``(e_mm, speed_kmh, bogie)``: the smallest eccentricity of either bogie at which the
    worst index reaches ``sperling`` (bisection to :data:`TOLERANCE_MM`)."""
    found = []
    for bogie in ("front", "rear"):
        lo, hi = SEARCH_MM
        if worst_sperling(vehicle, bogie, hi)[0] < sperling:
            continue
        while hi - lo > TOLERANCE_MM:
            mid = 0.5 * (lo + hi)
            if worst_sperling(vehicle, bogie, mid)[0] >= sperling:
                hi = mid
            else:
                lo = mid
        found.append((hi, worst_sperling(vehicle, bogie, hi)[1], bogie))
    if not found:
        return float("nan"), float("nan"), ""
    return min(found)


def derive_thresholds(vehicle: str = "chongqing-l2") -> dict:
    """``{"watch_mm", "alarm_mm", "basis"}``: the default thresholds and how they were derived.

    Costs about 100 evaluations of the linear model (a few seconds); the monitor keeps
    the result in its cache.
    """
    w0, _ = max(worst_sperling(vehicle, b, 0.0) for b in ("front", "rear"))
    watch, v_w, b_w = eccentricity_at(vehicle, WATCH_SPERLING)
    alarm, v_a, b_a = eccentricity_at(vehicle, ALARM_SPERLING)
    basis = (f"ride comfort of {vehicle} by the toolkit's linear model over the modified FRA class-6 track: "
             f"one bogie's driving tyres out of round in phase; the expected GB 5599 vertical Sperling index of "
             f"the worst car-body floor channel at the worst service speed ({vehicle} range, every "
             f"{SPEED_STEP_KMH:g} km/h) is {w0:.2f} with round tyres; watch_mm is the eccentricity at which it "
             f"reaches {WATCH_SPERLING:g} (limit of 'excellent'; {b_w} bogie, {v_w:g} km/h), alarm_mm the one at "
             f"which it reaches {ALARM_SPERLING:g} (limit of 'good'; {b_a} bogie, {v_a:g} km/h)")
    return {"watch_mm": round(float(watch), 3), "alarm_mm": round(float(alarm), 3), "basis": basis}
