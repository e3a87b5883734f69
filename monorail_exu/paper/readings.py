"""The readings of the study's runout and the modelling choices the reproduction is
repeated under.

A *reading* says how the 6 mm runout of the study's method 1 is phased over the eight
driving tyres: ``in_phase`` (every tyre phase 0: the model's default and the worst
case), ``track_fixed`` (one irregularity fixed to the beam: the study's method 1 read
literally, each tyre at the phase of its own track position), ``random`` (each tyre's
phase drawn uniformly, one draw per ``wheels.seed``; the reproduction reports the mean
and spread over :data:`RANDOM_SEEDS`). A *modelling variant* changes one modelling choice
of the vehicle (see :data:`MODEL_VARIANTS`). Adding a reading or a variant is one entry in its tuple.
"""
from __future__ import annotations

from dataclasses import dataclass, field

#: Seeds of the ``random`` reading (mean and spread over them). 16: the W rises' standard
#: error over 8 seeds (0.19-0.23 in the time domain) was as large as the differences the
#: verdicts judge; 16 halves the variance (about 0.14), and a verdict still within two
#: standard errors is reported ``undecided``.
RANDOM_SEEDS = tuple(range(1, 17))
#: Speeds of the modelling-choice sensitivity table, km/h.
SENSITIVITY_SPEEDS_KMH = (40.0, 50.0, 60.0, 70.0)


@dataclass(frozen=True)
class Reading:
    """One reading of the runout's phase over the driving tyres.

    Attributes
    ----------
    name : str
        Column value ``reading`` in the CSV files.
    defect : dict
        Keys of ``wheels.out_of_round[]`` besides ``tyres`` and ``amplitude_mm``.
    seeds : tuple of int
        ``wheels.seed`` values; more than one: mean and spread over them.
    description : str
    """

    name: str
    defect: dict
    seeds: tuple[int, ...] = (0,)
    description: str = ""

    def changes(self, amplitude_mm: float, seed: int) -> dict:
        """Dotted case changes of this reading at one eccentricity (mm) and seed."""
        defect = {"tyres": "all", "order": 1, "amplitude_mm": float(amplitude_mm), **self.defect}
        return {"wheels.out_of_round": [defect], "wheels.seed": int(seed)}


READINGS = (
    Reading("in_phase", {"phase": "in_phase"},
            description="the same runout phase on all eight driving tyres (the model's default)"),
    Reading("track_fixed", {"phase": "track_fixed"},
            description="one irregularity fixed to the beam, each driving tyre at its own track position "
                        "(the study's method 1 read literally)"),
    Reading("random", {"phase": "random"}, RANDOM_SEEDS,
            description=f"each driving tyre's phase drawn uniformly in [0, 2 pi), {len(RANDOM_SEEDS)} seeds"),
)


@dataclass(frozen=True)
class ModelVariant:
    """One modelling choice changed from the reference vehicle.

    Attributes
    ----------
    name : str
        Short name (``reading`` column of ``conclusions.csv`` is ``<reading>+<name>``).
    changes : dict
        Dotted case keys (vehicle keys under ``overrides.``).
    description : str
    same_car_at_line : bool
        The reservoir air spring made the same car as the reference one at each speed's
        out-of-round line (its parallel damper reduced by what the orifice adds there,
        :func:`monorail_exu.paper.sweep_keys.reservoir_changes`); ``changes`` is then
        only what it names.
    """

    name: str
    changes: dict = field(default_factory=dict)
    description: str = ""
    same_car_at_line: bool = False


#: The flexible guideway of the ``guideway_22m`` variant (cases/chongqing_guideway.yaml's).
GUIDEWAY_22M = {"span_m": 22.0, "section": "chongqing-pc-22m", "support": "simply_supported",
                "damping_ratio": 0.02, "modes_up_to_hz": 50.0}


def _relaxation(sigma_m: float) -> dict:
    """``relaxation_length`` (m) of the driving, guide and stabilizing tyres."""
    return {f"overrides.{tyre}.relaxation_length": sigma_m
            for tyre in ("driving_tyre", "guide_tyre", "stabilizing_tyre")}


MODEL_VARIANTS = (
    ModelVariant("reservoir", {"overrides.air_spring.model": "reservoir"},
                 "air spring with a surge reservoir (air_spring.model: reservoir, default reservoir parameters), "
                 "the same car: its parallel damper reduced by what the orifice adds at the out-of-round line, "
                 "so that the total damping at the line is the reference car's", same_car_at_line=True),
    ModelVariant("relaxation_0.25m", _relaxation(0.25), "relaxation length 0.25 m of every tyre's slip forces"),
    ModelVariant("relaxation_0.5m", _relaxation(0.5), "relaxation length 0.5 m of every tyre's slip forces"),
    ModelVariant("radius_gain_0.3", {"overrides.driving_tyre.effective_radius_gain": 0.3},
                 "effective rolling radius gain 0.3 (driving_tyre.effective_radius_gain)"),
    ModelVariant("guideway_22m", {"track.guideway": GUIDEWAY_22M},
                 "a flexible guideway: simply supported 22 m spans of the Chongqing PC section (track.guideway, "
                 "first vertical bending mode 5.24 Hz, 2 % modal damping)"),
)
#: The readings the modelling variants are evaluated under (deterministic readings:
#: a variant's verdicts would otherwise cost a seed sweep each).
VARIANT_READINGS = ("in_phase", "track_fixed")


def model_variants(sweep_mode: str) -> tuple[ModelVariant, ...]:
    """The modelling variants a reproduction runs: every one in the time domain; in the linear
    path of ``--quick``, which holds no contact moving along a bending span, those without a
    ``track.guideway``."""
    if sweep_mode == "time":
        return MODEL_VARIANTS
    return tuple(v for v in MODEL_VARIANTS if "track.guideway" not in v.changes)


def reading(name: str) -> Reading:
    """The reading called ``name``."""
    for r in READINGS:
        if r.name == name:
            return r
    raise KeyError(name)
