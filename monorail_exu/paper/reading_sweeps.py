"""Figs. 10, 12 and 14 under every reading of the runout, and the modelling-choice
variants: each a study (:mod:`monorail_exu.studies`, time domain on the pool with the
task cache, or the linear path in quick mode), summarized over the reading's seeds."""
from __future__ import annotations

import numpy as np

from monorail_exu.config.case import Case
from monorail_exu.paper.readings import MODEL_VARIANTS, READINGS, VARIANT_READINGS, Reading, reading
from monorail_exu.paper.settings import ECCENTRICITIES_MM, SCALED_KEYS, SCALINGS, SPEEDS_KMH, Settings, base_case

#: The four factors of Fig. 14 under every reading (the study's three and the air-spring damping).
READING_SCALED_KEYS = SCALED_KEYS + ("air_spring.vertical_damping",)
#: Eccentricities of Fig. 10 under the other readings in the time domain, mm.
READING_ECCENTRICITIES_MM = (0.0, 2.0, 4.0, 6.0, 8.0, 10.0)
#: Fig. 14's factors for a reading with several seeds (cost: one sweep per seed).
SEEDED_SCALINGS = (0.2, 0.6, 1.0, 1.4, 2.0)
#: The factor the verdicts compare with the nominal (doubling).
VERDICT_FACTOR = 2.0
LINE = "carbody_front_z.oor_amplitude"
SPERLING = "carbody_front_z.sperling"


def _study(settings: Settings, name: str, items: list[tuple[str, Case, dict]], mode: str | None = None) -> list[dict]:
    """Run ``items`` (label, case, parameters) at the study's speeds; one row per task."""
    from monorail_exu.studies import Study, run_study

    labels, cases, params = zip(*items)
    study = Study.from_cases(name, list(cases), labels=list(labels), parameters=list(params),
                             speeds_kmh=list(SPEEDS_KMH), mode=mode or settings.sweep_mode)
    result = run_study(study, out=settings.cache / name, workers=settings.workers, progress=False,
                       plot_metrics=())
    if result.failed:
        raise RuntimeError(f"study {name}: {len(result.failed)} tasks failed, e.g. {result.failed[0]}")
    return result.rows


def summarize(rows: list[dict], by: tuple[str, ...], values: tuple[str, ...]) -> list[dict]:
    """Mean, sample standard deviation, min and max of ``values`` over the rows that share ``by``.

    The spread of a ``random`` reading is over its seeds; a reading with one seed has
    std 0 and min = max = mean.
    """
    groups: dict[tuple, list[dict]] = {}
    for r in rows:
        groups.setdefault(tuple(r[k] for k in by), []).append(r)
    out = []
    for key, group in groups.items():
        row = dict(zip(by, key))
        row["n_seeds"] = len(group)
        for v in values:
            x = np.array([g[v] for g in group], dtype=float)
            row[f"{v}_mean"] = float(np.mean(x))
            row[f"{v}_std"] = float(np.std(x, ddof=1)) if x.size > 1 else 0.0
            row[f"{v}_min"] = float(np.min(x))
            row[f"{v}_max"] = float(np.max(x))
        out.append(row)
    return out


def _case(settings: Settings, rd: Reading, amplitude_mm: float, seed: int, changes: dict | None = None) -> Case:
    return base_case(settings, {**rd.changes(amplitude_mm, seed), **(changes or {})})


def fig10_readings(settings: Settings) -> list[dict]:
    """Car-body and bogie line amplitude against eccentricity under every reading (mean and
    spread over the seeds); the linear path scales the 1 mm response of each seed."""
    per_seed = []
    for rd in READINGS:
        if settings.sweep_mode == "linear":
            from monorail_exu.linear.path import linear_run_metrics

            for seed in rd.seeds:
                for v in SPEEDS_KMH:
                    unit = linear_run_metrics(_case(settings, rd, 1.0, seed), v)
                    for e in ECCENTRICITIES_MM:
                        per_seed.append({"reading": rd.name, "seed": seed, "speed_kmh": v, "eccentricity_mm": e,
                                         "carbody_front_z_amplitude": e * unit[LINE],
                                         "bogie_front_z_amplitude": e * unit["bogie_front_z.oor_amplitude"]})
            continue
        items = [(f"{rd.name}-s{seed}-e{e:g}", _case(settings, rd, e, seed),
                  {"reading": rd.name, "seed": seed, "eccentricity_mm": e})
                 for seed in rd.seeds for e in READING_ECCENTRICITIES_MM]
        for r in _study(settings, f"fig10_{rd.name}", items):
            per_seed.append({"reading": r["reading"], "seed": r["seed"], "speed_kmh": r["speed_kmh"],
                             "eccentricity_mm": r["eccentricity_mm"], "carbody_front_z_amplitude": r[LINE],
                             "bogie_front_z_amplitude": r["bogie_front_z.oor_amplitude"]})
    rows = summarize(per_seed, ("reading", "speed_kmh", "eccentricity_mm"),
                     ("carbody_front_z_amplitude", "bogie_front_z_amplitude"))
    return [dict(r, mode=settings.sweep_mode) for r in rows]


def fig12_readings(settings: Settings, changes: dict | None = None, readings=READINGS,
                   label: str = "") -> list[dict]:
    """Vertical W of the front floor with and without the 6 mm runout, and the line
    amplitude, per reading and speed (mean and spread over the seeds)."""
    items = []
    for rd in readings:
        for seed in rd.seeds:
            items.append((f"{rd.name}-s{seed}", _case(settings, rd, 6.0, seed, changes),
                          {"reading": rd.name, "seed": seed}))
    round_wheels = base_case(settings, {"wheels.out_of_round": [], **(changes or {})})
    items.append(("round", round_wheels, {"reading": "round", "seed": 0}))
    rows = _study(settings, f"fig12_readings{label}", items)
    w0 = {r["speed_kmh"]: r[SPERLING] for r in rows if r["reading"] == "round"}
    per_seed = [{"reading": r["reading"], "seed": r["seed"], "speed_kmh": r["speed_kmh"],
                 "sperling_with_oor": r[SPERLING], "sperling_rise": r[SPERLING] - w0[r["speed_kmh"]],
                 "carbody_front_z_amplitude": r[LINE]} for r in rows if r["reading"] != "round"]
    out = summarize(per_seed, ("reading", "speed_kmh"),
                    ("sperling_with_oor", "sperling_rise", "carbody_front_z_amplitude"))
    return [dict(r, sperling_without_oor=w0[r["speed_kmh"]], mode=settings.sweep_mode) for r in out]


def _scalings(settings: Settings, rd: Reading) -> tuple[float, ...]:
    return SEEDED_SCALINGS if len(rd.seeds) > 1 else SCALINGS


def fig14_readings(settings: Settings, in_phase_rows: list[dict]) -> list[dict]:
    """Line amplitude relative to the nominal with the four parameters scaled, per reading
    (the ratio taken per seed, then its mean and spread over the seeds).

    ``in_phase_rows`` are the rows of Fig. 14 (``fig14_scaling.csv``, the in-phase
    reading): only the air-spring damping is computed anew for that reading.
    """
    per_seed = [{"reading": "in_phase", "seed": 0, "parameter": r["parameter"], "factor": r["factor"],
                 "speed_kmh": r["speed_kmh"], "relative_amplitude": r["relative_amplitude"],
                 "carbody_front_z_amplitude": r["carbody_front_z_amplitude"]} for r in in_phase_rows]
    items = []
    for rd in READINGS:
        keys = ("air_spring.vertical_damping",) if rd.name == "in_phase" else READING_SCALED_KEYS
        for seed in rd.seeds:
            for key in keys:
                for s in _scalings(settings, rd):
                    items.append((f"{rd.name}-s{seed}-{key}={s:g}",
                                  _case(settings, rd, 6.0, seed, {f"scale.{key}": s}),
                                  {"reading": rd.name, "seed": seed, "parameter": key, "factor": s}))
    rows = _study(settings, "fig14_readings", items)
    nominal = {(r["reading"], r["seed"], r["parameter"], r["speed_kmh"]): r[LINE] for r in rows if r["factor"] == 1.0}
    for r in rows:
        a = r[LINE]
        per_seed.append({"reading": r["reading"], "seed": r["seed"], "parameter": r["parameter"],
                         "factor": r["factor"], "speed_kmh": r["speed_kmh"],
                         "relative_amplitude": a / nominal[(r["reading"], r["seed"], r["parameter"], r["speed_kmh"])],
                         "carbody_front_z_amplitude": a})
    out = summarize(per_seed, ("reading", "parameter", "factor", "speed_kmh"),
                    ("relative_amplitude", "carbody_front_z_amplitude"))
    return [dict(r, mode=settings.sweep_mode) for r in out]


def variant_sweeps(settings: Settings) -> dict[str, dict]:
    """Each modelling variant under :data:`VARIANT_READINGS`: Fig. 12's W and line at the
    nominal parameters and the four parameters doubled (what the verdicts compare).

    Returns
    -------
    dict
        ``<reading>+<variant>`` -> ``{"fig12": rows like :func:`fig12_readings`,
        "scaling": {parameter: {speed: relative amplitude at VERDICT_FACTOR}}, "changes": dict}``.
    """
    out = {}
    for variant in MODEL_VARIANTS:
        for name in VARIANT_READINGS:
            rd = reading(name)
            label = f"{rd.name}+{variant.name}"
            fig12 = fig12_readings(settings, variant.changes, (rd,), label=f"_{label}")
            items = [(f"{key}={VERDICT_FACTOR:g}",
                      _case(settings, rd, 6.0, rd.seeds[0], {**variant.changes, f"scale.{key}": VERDICT_FACTOR}),
                      {"parameter": key}) for key in READING_SCALED_KEYS]
            rows = _study(settings, f"variant_{label}", items)
            nominal = {r["speed_kmh"]: r["carbody_front_z_amplitude_mean"] for r in fig12}
            scaling = {key: {r["speed_kmh"]: r[LINE] / nominal[r["speed_kmh"]] for r in rows if r["parameter"] == key}
                       for key in READING_SCALED_KEYS}
            out[label] = {"fig12": fig12, "scaling": scaling, "changes": variant.changes}
    return out


def sensitivity_table(fig12: list[dict], variants: dict[str, dict]) -> list[dict]:
    """Car-body floor line amplitude and vertical W at 40-70 km/h of each modelling variant
    beside its reading's reference model (relative change in %)."""
    ref = {(r["reading"], r["speed_kmh"]): r for r in fig12}
    rows = []
    for label, data in variants.items():
        name, _, variant = label.partition("+")
        for r in data["fig12"]:
            base = ref[(name, r["speed_kmh"])]
            a, a0 = r["carbody_front_z_amplitude_mean"], base["carbody_front_z_amplitude_mean"]
            w, w0 = r["sperling_with_oor_mean"], base["sperling_with_oor_mean"]
            rows.append({"reading": name, "variant": variant, "speed_kmh": r["speed_kmh"],
                         "carbody_front_z_amplitude": a, "reference_amplitude": a0,
                         "amplitude_change_pct": 100 * (a / a0 - 1),
                         "sperling_with_oor": w, "reference_sperling": w0, "sperling_change": w - w0,
                         "mode": r["mode"]})
    return rows


def doubled(fig14: list[dict], name: str) -> dict[str, dict[float, float]]:
    """{parameter: {speed: mean relative amplitude at VERDICT_FACTOR}} of one reading of Fig. 14."""
    return {key: {r["speed_kmh"]: r["relative_amplitude_mean"] for r in fig14
                  if r["reading"] == name and r["parameter"] == key and r["factor"] == VERDICT_FACTOR}
            for key in READING_SCALED_KEYS}


def task_count(settings: Settings) -> dict[str, int]:
    """Tasks (one case at one speed) of each reading study, for the cost estimate."""
    n_v = len(SPEEDS_KMH)
    counts = {"fig10": 0, "fig12": n_v, "fig14": 0, "variants": 0}
    for rd in READINGS:
        n_s = len(rd.seeds)
        if settings.sweep_mode == "time":
            counts["fig10"] += n_s * len(READING_ECCENTRICITIES_MM) * n_v
        counts["fig12"] += n_s * n_v
        keys = 1 if rd.name == "in_phase" else len(READING_SCALED_KEYS)
        counts["fig14"] += n_s * keys * len(_scalings(settings, rd)) * n_v
    counts["variants"] = len(MODEL_VARIANTS) * len(VARIANT_READINGS) * (2 + len(READING_SCALED_KEYS)) * n_v
    return counts
