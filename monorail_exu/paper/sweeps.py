"""The sweeps of Figs. 10 and 14: eccentricity and parameter scalings, as studies
(time domain) or by the linear frequency-domain path (quick mode)."""
from __future__ import annotations

from pathlib import Path

from monorail_exu.paper.settings import ECCENTRICITIES_MM, SCALED_KEYS, SCALINGS, SPEEDS_KMH, Settings, base_case


def fig10_sweep(settings: Settings) -> list[dict]:
    """Car-body and bogie amplitude at v / C against eccentricity, per speed."""
    rows = []
    if settings.sweep_mode == "linear":
        from monorail_exu.linear.path import linear_run_metrics

        for v in SPEEDS_KMH:
            one_mm = base_case(settings, {"wheels.out_of_round": [{"tyres": "all", "amplitude_mm": 1.0}]})
            unit = linear_run_metrics(one_mm, v)
            for e in ECCENTRICITIES_MM:
                rows.append({"speed_kmh": v, "eccentricity_mm": e,
                             "carbody_front_z_amplitude": e * unit["carbody_front_z.oor_amplitude"],
                             "bogie_front_z_amplitude": e * unit["bogie_front_z.oor_amplitude"],
                             "max_liftoff_s": float("nan"), "mode": "linear"})
        return rows
    from monorail_exu.studies import Study, run_study

    cases, labels, params = [], [], []
    for e in ECCENTRICITIES_MM:
        cases.append(base_case(settings, {"wheels.out_of_round": [{"tyres": "all", "amplitude_mm": e}]}))
        labels.append(f"e={e:g}mm")
        params.append({"eccentricity_mm": e})
    study = Study.from_cases("fig10_eccentricity", cases, labels=labels, parameters=params,
                             speeds_kmh=list(SPEEDS_KMH), mode="time")
    result = run_study(study, out=_scratch(settings) / "fig10_eccentricity", workers=settings.workers,
                       progress=False)
    for r in result.rows:
        rows.append({"speed_kmh": r["speed_kmh"], "eccentricity_mm": r["eccentricity_mm"],
                     "carbody_front_z_amplitude": r.get("carbody_front_z.oor_amplitude"),
                     "bogie_front_z_amplitude": r.get("bogie_front_z.oor_amplitude"),
                     "max_liftoff_s": r.get("max_liftoff_s"), "mode": "time"})
    return rows


def fig14_sweep(settings: Settings) -> list[dict]:
    """Amplitude at v / C with car-body mass, bogie mass, air-spring stiffness scaled."""
    from monorail_exu.studies import Study, run_study

    cases, labels, params = [], [], []
    for key in SCALED_KEYS:
        for s in SCALINGS:
            cases.append(base_case(settings, {f"scale.{key}": s}))
            labels.append(f"{key}={s:g}")
            params.append({"parameter": key, "factor": s})
    study = Study.from_cases("fig14_scaling", cases, labels=labels, parameters=params,
                             speeds_kmh=list(SPEEDS_KMH), mode=settings.sweep_mode)
    result = run_study(study, out=_scratch(settings) / "fig14_scaling", workers=settings.workers, progress=False)
    base = {}
    for r in result.rows:
        if r["factor"] == 1.0:
            base[r["speed_kmh"]] = r["carbody_front_z.oor_amplitude"]
    rows = []
    for r in result.rows:
        a = r["carbody_front_z.oor_amplitude"]
        rows.append({"parameter": r["parameter"], "factor": r["factor"], "speed_kmh": r["speed_kmh"],
                     "rolling_circumference_m": round(r["rolling_circumference_m"], 5),
                     "oor_frequency_hz": round(r["oor_frequency_hz"], 4),
                     "carbody_front_z_amplitude": a, "relative_amplitude": a / base[r["speed_kmh"]],
                     "bogie_front_z_amplitude": r["bogie_front_z.oor_amplitude"], "mode": settings.sweep_mode})
    return rows


def _scratch(settings: Settings) -> Path:
    return settings.cache


