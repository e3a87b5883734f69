"""``conclusions.csv``: the study's six conclusions judged under every reading of the
runout and every modelling variant that changes a verdict, from the reproduction's runs."""
from __future__ import annotations

from monorail_exu.paper.reading_sweeps import doubled
from monorail_exu.paper.readings import READINGS, reading
from monorail_exu.paper.settings import SPEEDS_KMH, Reproduction, Settings, base_case
from monorail_exu.paper.tables import abnormal_frequency
from monorail_exu.paper.verdicts import CONCLUSIONS, all_verdicts
from monorail_exu.simulation.run import RunResult, simulate_run


def strongest_wavelengths(runs: dict[float, RunResult]) -> tuple[dict[float, float], float]:
    """Wavelength v / f (m) of the strongest car-body floor line in 2.5-12 Hz per speed, and
    the mean rolling circumference (m) of the runs."""
    wl = {v: (v / 3.6) / abnormal_frequency(r.response) for v, r in runs.items()}
    c = sum(r.rolling_circumference_m for r in runs.values()) / len(runs)
    return wl, c


def wavelength_runs(settings: Settings, name: str, changes: dict | None = None) -> dict[float, RunResult]:
    """Time-domain runs of a reading (its first seed) at 6 mm, one per speed."""
    rd = reading(name)
    case = base_case(settings, {**rd.changes(6.0, rd.seeds[0]), **(changes or {})})
    return {v: simulate_run(case, v) for v in SPEEDS_KMH}


def verdict_inputs(rep: Reproduction) -> dict[str, dict]:
    """Per reading (and ``<reading>+<variant>``): the W rises, the doubled-parameter ratios
    and the strongest line's wavelengths the rules compare."""
    fig12 = rep.tables["fig12_readings"]
    fig14 = rep.tables["fig14_readings"]
    out = {}
    for rd in READINGS:
        runs = rep.oor if rd.name == "in_phase" else wavelength_runs(rep.settings, rd.name)
        wl, c = strongest_wavelengths(runs)
        out[rd.name] = {"rise": {r["speed_kmh"]: r["sperling_rise_mean"] for r in fig12 if r["reading"] == rd.name},
                        "scaling": doubled(fig14, rd.name), "wavelength_m": wl, "circumference_m": c}
    for label, data in rep.variants.items():
        name = label.partition("+")[0]
        wl, c = strongest_wavelengths(wavelength_runs(rep.settings, name, data["changes"]))
        out[label] = {"rise": {r["speed_kmh"]: r["sperling_rise_mean"] for r in data["fig12"]},
                      "scaling": data["scaling"], "wavelength_m": wl, "circumference_m": c}
    return out


def conclusions_table(inputs: dict[str, dict]) -> list[dict]:
    """Rows ``conclusion, reading, verdict, evidence``: every conclusion under every reading,
    and under a ``<reading>+<variant>`` only where the variant changes that reading's verdict."""
    verdicts = {label: all_verdicts(d["rise"], d["scaling"], d["wavelength_m"], d["circumference_m"])
                for label, d in inputs.items()}
    rows = []
    for k, text in CONCLUSIONS.items():
        for label, v in verdicts.items():
            base = label.partition("+")[0]
            if label != base and v[k][0] == verdicts[base][k][0]:
                continue
            rows.append({"conclusion": text, "reading": label, "verdict": v[k][0], "evidence": v[k][1]})
    return rows
