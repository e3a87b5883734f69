"""A synthetic fleet: a few trains' in-service recordings over weeks, wheels wearing at known rates.

Each train has one instrumented car; each of its bogies a wheel set whose order-1
runout (in-phase equivalent of its four driving tyres) grows linearly,
``e(t) = e0 + rate * t / 30 d``. Every recording is one synthetic field test of the
diagnosis's generator (:func:`~monorail_exu.diagnosis.synth.synthesize`: its own track
seed and roughness scale, parameter scatter, sensor noise) with the wheel sets' runouts
of that day put on the driving tyres, at varying speed (one speed profile per
recording, in turn from ``profiles``). The tyres' phases are drawn once per wheel set
(:func:`~monorail_exu.diagnosis.effects.wheel.layout`) and kept as the wheel wears, and
the per-tyre amplitude is scaled so that the bogie's in-phase equivalent is exactly
``e(t)``.

The fleet folder is ``<out>/<train>/<YYYY-MM-DD>/car<k>/`` with the manifest keys
``train``, ``car`` and ``recorded_at``; the truth (every recording's true equivalents,
every wheel set's ``e0`` and rate) is returned and written only where asked, outside the
fleet.
"""
from __future__ import annotations

import datetime as _dt
import logging
from pathlib import Path

import numpy as np
import yaml

from monorail_exu.errors import CaseError

log = logging.getLogger(__name__)

TRUTH_FORMAT = "monorail-fleet-truth/1"

#: A small default fleet: (train, car, {bogie: (e0 mm, rate mm per 30 days)}).
DEFAULT_TRAINS = (
    {"train": "T01", "car": 1, "wear": {"front": (0.3, 0.6), "rear": (0.0, 0.0)}},
    {"train": "T02", "car": 4, "wear": {"front": (0.0, 0.0), "rear": (0.5, 0.9)}},
    {"train": "T03", "car": 2, "wear": {"front": (0.0, 0.0), "rear": (0.0, 0.0)}},
)
#: Speed profiles of the recordings, used in turn (``docs/diagnosis-output.md``'s synth runs).
DEFAULT_PROFILES = ("ramp:40-60", "braking:60-40", "wander:55")


def _check_trains(trains) -> list[dict]:
    out = []
    for i, t in enumerate(trains):
        try:
            train, car, wear = str(t["train"]), int(t["car"]), dict(t.get("wear") or {})
        except (KeyError, TypeError, ValueError):
            raise CaseError(f"trains[{i}]: expected train, car and wear") from None
        for b, v in wear.items():
            if b not in ("front", "rear") or len(v) != 2 or min(float(v[0]), float(v[1])) < 0:
                raise CaseError(f"trains[{i}].wear.{b}: expected front/rear: (e0_mm >= 0, rate_mm_per_30d >= 0)")
        out.append({"train": train, "car": car, "wear": {b: (float(v[0]), float(v[1])) for b, v in wear.items()}})
    return out


def runouts(wear: dict, days: float, seed: int, driving: list[str]) -> tuple[list[dict], dict]:
    """Per-tyre out-of-round entries of a car on a day, and each bogie's true equivalent (mm)."""
    from monorail_exu.diagnosis.effects.wheel import layout

    entries, truth = [], {}
    for k, bogie in enumerate(("front", "rear")):
        e0, rate = wear.get(bogie, (0.0, 0.0))
        e = e0 + rate * days / 30.0
        truth[bogie] = round(e, 6)
        if e <= 0:
            continue
        p = {"eccentricity_mm": e, "bogie": bogie, "axle": "all", "in_phase": False}
        entries += layout("wheel_oor", p, driving, seed * 2 + k)[0]
    return entries, truth


def synthesize_fleet(out, trains=DEFAULT_TRAINS, start: str = "2027-03-01T08:00:00+08:00",
                     days=(0, 14, 28, 42), profiles=DEFAULT_PROFILES, duration_s: float = 40.0,
                     seed: int = 0, channels=None, force: bool = False, progress: bool = False) -> dict:
    """Write a synthetic fleet folder; return its truth.

    Parameters
    ----------
    out : path
        The fleet folder (refused when not empty, unless ``force``).
    trains : sequence of dict
        ``{"train": "T01", "car": 1, "wear": {"front": (e0_mm, rate_mm_per_30d), ...}}``;
        a bogie not named is round.
    start : str
        ISO 8601 time (with time zone) of day 0.
    days : sequence of float
        Days after ``start`` of the recordings (the same for every train).
    profiles : sequence of str
        Speed profiles (``ramp:40-60``, ``braking:60-40``, ``wander:55``, or a constant
        speed), used in turn.
    duration_s : float
        Recorded length, s (at least 20: the diagnosis's two halves of 10 s; at 40 s the
        order-1 estimate of one recording is within about 10 % of the truth).
    seed : int
        Seed of everything random (each recording gets its own from it).
    channels : list of str, optional
        Channels recorded (default all).
    force : bool
        Replace a non-empty folder.

    Returns
    -------
    dict
        ``format``, ``wheel_sets`` (train, car, bogie, ``e0_mm``, ``rate_mm_per_30d``) and
        ``recordings`` (path, train, car, recorded_at, ``equivalent_mm`` per bogie).
    """
    from monorail_exu.config.vehicle import load_vehicle
    from monorail_exu.diagnosis.synth import synthesize
    from monorail_exu.diagnosis.synth.settings import base_case_dict
    from monorail_exu.files.plain import write_yaml
    from monorail_exu.files.results import check_target, staged_folder
    from monorail_exu.model.layout import tyre_layout
    from monorail_exu.monitoring.discover import parse_time

    trains = _check_trains(trains)
    t0 = parse_time(start)
    out = Path(out)
    check_target(out, force)
    base = base_case_dict()
    driving = [t.name for t in tyre_layout(load_vehicle(base["vehicle"])) if t.kind == "driving"]
    truth = {"format": TRUTH_FORMAT, "start": start,
             "wheel_sets": [{"train": t["train"], "car": t["car"], "bogie": b, "e0_mm": t["wear"].get(b, (0, 0))[0],
                             "rate_mm_per_30d": t["wear"].get(b, (0, 0))[1]}
                            for t in trains for b in ("front", "rear")],
             "recordings": []}
    with staged_folder(out, force) as tmp:
        n = 0
        for i, t in enumerate(trains):
            for j, d in enumerate(days):
                when = t0 + _dt.timedelta(days=float(d))
                rel = f"{t['train']}/{when.date().isoformat()}/car{t['car']}"
                entries, eq = runouts(t["wear"], float(d), seed * 1000 + i, driving)
                case = dict(base, wheels={"out_of_round": entries}) if entries else base
                rec_seed = int(np.random.SeedSequence([seed, i, j]).generate_state(1)[0] % (2**31 - 1))
                folder = tmp / rel
                synthesize("none", speeds_kmh=[profiles[n % len(profiles)]], out=folder, duration_s=duration_s,
                           seed=rec_seed, channels=channels, base_case=case, progress=progress)
                manifest = folder / "manifest.yaml"
                data = yaml.safe_load(manifest.read_text(encoding="utf-8"))
                data.update({"train": t["train"], "car": t["car"], "recorded_at": when.isoformat()})
                write_yaml(manifest, data)
                truth["recordings"].append({"path": rel, "train": t["train"], "car": t["car"],
                                            "recorded_at": when.isoformat(), "equivalent_mm": eq,
                                            "speed_profile": profiles[n % len(profiles)]})
                log.info("fleet: %s written", rel)
                n += 1
    return truth
