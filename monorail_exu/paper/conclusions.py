"""``conclusions.csv``: the study's conclusions judged under every reading of the
runout and every modelling variant that changes a verdict, from the reproduction's runs."""
from __future__ import annotations

import os

from monorail_exu.config.case import Case
from monorail_exu.paper.reading_sweeps import per_seed_rises, per_seed_sweeps
from monorail_exu.paper.readings import READINGS, reading
from monorail_exu.paper.settings import SPEEDS_KMH, Reproduction, Settings, base_case
from monorail_exu.paper.tables import abnormal_frequency
from monorail_exu.paper.verdicts import CONCLUSIONS, all_verdicts
from monorail_exu.simulation.run import simulate_run


def strongest_wavelength(case: Case, speed_kmh: float) -> tuple[float, float]:
    """Wavelength v / f (m) of the strongest car-body floor line in 2.5-12 Hz of a time-domain
    run, and its rolling circumference (m)."""
    run = simulate_run(case, speed_kmh)
    return (speed_kmh / 3.6) / abnormal_frequency(run.response), run.rolling_circumference_m


def wavelength_sets(settings: Settings,
                    sets: dict[str, dict[float, dict]]) -> dict[str, tuple[dict[float, float], float]]:
    """For each name -> {speed: dotted changes of the main case}: per speed the strongest
    line's wavelength (m) and the mean rolling circumference (m); the runs on
    ``settings.workers`` processes."""
    from concurrent.futures import ProcessPoolExecutor

    jobs = [(name, v, base_case(settings, by_speed[v])) for name, by_speed in sets.items() for v in SPEEDS_KMH]
    workers = settings.workers or os.cpu_count() or 1
    if workers == 1:
        results = [strongest_wavelength(case, v) for _, v, case in jobs]
    else:
        with ProcessPoolExecutor(max_workers=workers) as pool:
            results = list(pool.map(strongest_wavelength, [c for *_, c in jobs], [v for _, v, _ in jobs]))
    out: dict[str, tuple[dict, list]] = {}
    for (name, v, _), (wl, c) in zip(jobs, results):
        wls, cs = out.setdefault(name, ({}, []))
        wls[v] = wl
        cs.append(c)
    return {name: (wls, sum(cs) / len(cs)) for name, (wls, cs) in out.items()}


def verdict_inputs(rep: Reproduction) -> dict[str, dict]:
    """Per reading (and ``<reading>+<variant>``): the per-seed W rises, the per-seed sweeps
    and the strongest line's wavelengths (time-domain runs of the reading's first seed at
    6 mm) the rules compare."""
    fig12 = rep.tables["fig12_readings_seeds"]
    fig14 = rep.tables["fig14_readings_seeds"]
    sets = {rd.name: {v: rd.changes(6.0, rd.seeds[0]) for v in SPEEDS_KMH} for rd in READINGS}
    for label, data in rep.variants.items():
        rd = reading(label.partition("+")[0])
        sets[label] = {v: {**rd.changes(6.0, rd.seeds[0]), **data["changes"][v]} for v in SPEEDS_KMH}
    wavelengths = wavelength_sets(rep.settings, sets)
    out = {}
    for rd in READINGS:
        wl, c = wavelengths[rd.name]
        out[rd.name] = {"rise": per_seed_rises(fig12, rd.name), "sweeps": per_seed_sweeps(fig14, rd.name),
                        "wavelength_m": wl, "circumference_m": c}
    for label, data in rep.variants.items():
        wl, c = wavelengths[label]
        out[label] = {"rise": data["rise"], "sweeps": data["sweeps"], "wavelength_m": wl, "circumference_m": c}
    return out


def conclusions_table(inputs: dict[str, dict]) -> list[dict]:
    """Rows ``conclusion, reading, verdict, evidence``: every conclusion under every reading,
    and under a ``<reading>+<variant>`` only where the variant changes that reading's verdict."""
    verdicts = {label: all_verdicts(d["rise"], d["sweeps"], d["wavelength_m"], d["circumference_m"])
                for label, d in inputs.items()}
    rows = []
    for k, text in CONCLUSIONS.items():
        for label, v in verdicts.items():
            base = label.partition("+")[0]
            if label != base and v[k][0] == verdicts[base][k][0]:
                continue
            rows.append({"conclusion": text, "reading": label, "verdict": v[k][0], "evidence": v[k][1]})
    return rows


def variant_verdicts(inputs: dict[str, dict]) -> dict[str, dict[str, str]]:
    """Every conclusion's verdict under every ``<reading>+<variant>`` of ``inputs`` (from
    :func:`verdict_inputs`), changed or not: label -> conclusion key -> verdict."""
    return {label: {k: v[0] for k, v in all_verdicts(d["rise"], d["sweeps"], d["wavelength_m"],
                                                      d["circumference_m"]).items()}
            for label, d in inputs.items() if "+" in label}
