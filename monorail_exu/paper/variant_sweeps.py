"""The modelling variants under the deterministic readings: Fig. 12's W and line at the
nominal parameters and the verdicts' sweeps (each parameter alone, the car-body mass with
its rolling circumference held), one study per speed so that a variant may depend on the
speed (the reservoir car made the same car at each speed's line)."""
from __future__ import annotations

from monorail_exu.config.vehicle import Vehicle
from monorail_exu.paper.reading_sweeps import (
    LINE,
    MASS_HELD,
    READING_SCALED_KEYS,
    SEEDED_SCALINGS,
    _case,
    _study,
    fig12_seeds,
    fig12_summary,
    per_seed_rises,
)
from monorail_exu.paper.readings import VARIANT_READINGS, ModelVariant, model_variants, reading
from monorail_exu.paper.settings import SPEEDS_KMH, Settings, base_case
from monorail_exu.paper.sweep_keys import reservoir_changes, sweep_changes

#: The sweeps of a variant: the verdicts' four (the car-body mass with C held).
VARIANT_KEYS = (MASS_HELD,) + READING_SCALED_KEYS[1:]
#: A variant's factors (20-200 %, the nominal from its Fig. 12 run).
VARIANT_SCALINGS = tuple(s for s in SEEDED_SCALINGS if s != 1.0)


def point_changes(vehicle: Vehicle, variant: ModelVariant, speed_kmh: float, parameter: str | None = None,
                  factor: float = 1.0) -> dict | None:
    """Dotted case changes of one variant at one speed and sweep point (None: not realizable)."""
    if variant.same_car_at_line:
        return reservoir_changes(vehicle, speed_kmh, parameter, factor)
    changes = dict(variant.changes)
    if parameter is not None:
        changes.update(sweep_changes(vehicle, parameter, factor))
    return changes


def _one_speed(settings: Settings, vehicle: Vehicle, variant: ModelVariant, name: str, v: float) -> tuple:
    """Fig. 12's per-seed rows and the sweeps' rows of one variant and reading at one speed."""
    rd = reading(name)
    label = f"{rd.name}+{variant.name}"
    nominal = point_changes(vehicle, variant, v)
    fig12 = fig12_seeds(settings, nominal, (rd,), label=f"_{label}_v{v:g}", speeds_kmh=(v,))
    items = []
    for key in VARIANT_KEYS:
        for s in VARIANT_SCALINGS:
            changes = point_changes(vehicle, variant, v, key, s)
            if changes is not None:
                items.append((f"{key}={s:g}", _case(settings, rd, 6.0, rd.seeds[0], changes),
                              {"parameter": key, "factor": s}))
    return fig12, _study(settings, f"variant_{label}_v{v:g}", items, speeds_kmh=(v,)), nominal


def variant_sweeps(settings: Settings) -> dict[str, dict]:
    """Each modelling variant (:func:`~monorail_exu.paper.readings.model_variants`) under
    :data:`VARIANT_READINGS`.

    Returns
    -------
    dict
        ``<reading>+<variant>`` -> ``{"fig12": rows like :func:`fig12_summary`, "rise":
        {speed: [W rise]}, "sweeps": {parameter: {speed: {factor: [relative line]}}},
        "changes": {speed: dotted changes at the nominal parameters}}``.
    """
    vehicle = base_case(settings).vehicle
    out = {}
    for variant in model_variants(settings.sweep_mode):
        for name in VARIANT_READINGS:
            seeds, sweeps, changes = [], {key: {} for key in VARIANT_KEYS}, {}
            for v in SPEEDS_KMH:
                fig12, rows, changes[v] = _one_speed(settings, vehicle, variant, name, v)
                seeds += fig12
                a0 = fig12[0]["carbody_front_z_amplitude"]
                for key in VARIANT_KEYS:
                    sweeps[key][v] = {1.0: [1.0], **{r["factor"]: [r[LINE] / a0] for r in rows
                                                     if r["parameter"] == key}}
            out[f"{name}+{variant.name}"] = {"fig12": fig12_summary(seeds, settings.sweep_mode),
                                             "rise": per_seed_rises(seeds, name), "sweeps": sweeps,
                                             "changes": changes}
    return out


def variant_task_count(settings: Settings) -> int:
    """Tasks (one case at one speed) of the variants, an upper bound (points that cannot be
    built are left out)."""
    per_speed = 2 + len(VARIANT_KEYS) * len(VARIANT_SCALINGS)
    return len(model_variants(settings.sweep_mode)) * len(VARIANT_READINGS) * per_speed * len(SPEEDS_KMH)
