"""The diagnosis of a measured data set against its baseline model.

``diagnose(measurement)`` runs four steps (``docs/diagnosis-output.md``):

0. Nuisances. Per-channel noise floor and the track scale of the baseline
   (:mod:`.locate`).
1. Locate. Welch PSD of every run and channel against the baseline's model PSD on the
   same bins; significant excess peaks (:mod:`.gap`, :mod:`.locate`).
2. Characterise. Speed dependence of the strongest peak, stationarity, transmission
   paths (:mod:`.characterise`).
3. Explain. Every effect of the catalogue added to the baseline and fitted on the FIT
   records (:mod:`.effects`).
4. Judge. The gap metric on the HOLD-OUT records: the verdict is the effect that
   shrinks it most, or ``none`` when nothing beats the noise: the hold-out gap of the
   baseline is below :data:`NONE_GAP_DB`, or the best effect leaves more than
   :data:`NONE_RATIO` of it.
5. Further effects. Forward selection of effects on top of the verdict, each kept if it
   shrinks the hold-out gap left before it by at least 30 % (``verdict.also``,
   :mod:`.further`); ``shrinkage.after`` and the fitted spectra are those of the model
   with all of them.

Transients. A local defect adds little to an averaged spectrum; it is searched for in
time (:mod:`.transient_search`, a matched filter over every lag of every run). A
significant one is part of every track-scale fit (its PSD is subtracted from the
measurement there), so that the rough-track explanation does not absorb its energy.
Where the averaged spectra say ``none``, ``local_defect`` is judged in time on its
passage evidence: held out, or in sample for a defect seen once
(:mod:`.transient_verdict`).

Runs that carry a per-sample speed (the measurement format's column ``speed_kmh``) are
recorded at their own mean speeds, cut into pieces where the speed leaves +-5 % of its
mean, and their speed dependence is decided in the distance domain (order tracking;
:func:`records_of`, :func:`characterise_varying_speed`).

Optionally (``confirm=True``) the verdict's deterministic part (its lines or transient)
is simulated in the time domain at every hold-out speed with a smooth track and its
Welch PSD replaces the linear one; the resulting gap is reported beside the linear one
(:func:`confirm_in_time_domain`).
"""
from __future__ import annotations

import logging
import time
import warnings
from dataclasses import dataclass, field

import numpy as np

from monorail_exu.config.case import Case, load_case
from monorail_exu.config.vehicle import load_vehicle
from monorail_exu.diagnosis.bank import ModelBank
from monorail_exu.diagnosis.characterise import Characterisation, characterise
from monorail_exu.diagnosis.effects import CATALOGUE, EFFECTS, FITTERS
from monorail_exu.diagnosis.fitting import Context, Fit, baseline_circumference
from monorail_exu.diagnosis.further import FurtherEffect, further_effects
from monorail_exu.diagnosis.locate import Peak, base_model, candidate_exclusions, find_peaks, fit_nuisance
from monorail_exu.diagnosis.order_character import RunOrders, characterise_in_distance, run_orders
from monorail_exu.diagnosis.records import (
    Record,
    build_records,
    build_varying_speed_records,
    check_lengths,
    has_varying_speed,
)
from monorail_exu.diagnosis.spectra import welch_grid
from monorail_exu.diagnosis.transient_search import TransientDetection, detect_transient, transient_extra
from monorail_exu.diagnosis.transient_verdict import TransientJudgement, judge_transient
from monorail_exu.errors import CaseError, MeasurementError
from monorail_exu.files.measurement import Measurement, read_measurement
from monorail_exu.files.plain import json_text, plain

log = logging.getLogger(__name__)

FORMAT = "monorail-diagnosis/1"
METRIC = "psd_excess_db"
DEFAULT_VEHICLE = "chongqing-l2"
#: A hold-out gap of the baseline below this is noise and model form, dB.
NONE_GAP_DB = 0.5
#: The verdict must shrink the hold-out gap to at most this fraction of it.
NONE_RATIO = 0.8
#: At most this many peaks are reported.
MAX_PEAKS = 100


# --------------------------------------------------------------------------------------
# the result
# --------------------------------------------------------------------------------------
@dataclass
class HypothesisResult:
    """One effect tried: its fit and its score on the hold-out records."""

    fit: Fit
    gap_after: float
    score: float
    in_sample: bool = False

    @property
    def effect(self) -> str:
        return self.fit.effect

    def as_dict(self) -> dict:
        out = {"effect": self.effect, "score": round(self.score, 4),
               "parameters": contract_parameters(self.effect, self.fit.parameters),
               "gap_after": round(self.gap_after, 4)}
        if self.in_sample:
            out["in_sample"] = True
        return out


@dataclass
class Diagnosis:
    """Result of :func:`diagnose`; :meth:`to_dict` is ``diagnosis.json``.

    Attributes
    ----------
    dataset : str
        The data set as the user named it (its path).
    baseline : str
        Name of the baseline (vehicle name, or the case's name with ``--case``).
    track_scale : float
        Fitted amplitude factor on the baseline's track spectrum (the verdict's).
    noise_floor : dict of str to float
        White sensor-noise floor per channel, (m/s^2)^2/Hz.
    peaks : list of Peak
        Significant excess of the measurement over the baseline, strongest first.
    character : Characterisation
    hypotheses : list of HypothesisResult
        Every effect tried, best first.
    verdict : HypothesisResult
    before, after : float
        Hold-out gap of the baseline and of the fitted model (the verdict and any further
        effects), dB.
    fit_runs, holdout_runs : list of str
    runs : list of Record
        The whole runs (for spectra and plots).
    bank : ModelBank
    confirmation : dict or None
        Time-domain check of the verdict (see :func:`confirm_in_time_domain`).
    timing_s : dict
        Wall time per step.
    also : list of FurtherEffect
        Further effects on top of the verdict, in the order chosen (``verdict.also``).
    detection : TransientDetection or None
        The most significant transient found in time.
    judgement : TransientJudgement or None
        ``local_defect`` judged in time on its passage evidence (a significant
        transient only); in sample for a defect seen once.
    """

    dataset: str
    baseline: str
    track_scale: float
    noise_floor: dict
    peaks: list
    character: Characterisation
    hypotheses: list
    verdict: HypothesisResult
    before: float
    after: float
    fit_runs: list
    holdout_runs: list
    runs: list = field(repr=False, default_factory=list)
    pieces: list = field(repr=False, default_factory=list)
    bank: ModelBank | None = field(repr=False, default=None)
    measurement: Measurement | None = field(repr=False, default=None)
    confirmation: dict | None = None
    timing_s: dict = field(default_factory=dict)
    warnings: list = field(default_factory=list)
    also: list = field(default_factory=list)
    detection: TransientDetection | None = None
    judgement: TransientJudgement | None = None
    orders: list = field(repr=False, default_factory=list)

    @property
    def fitted(self) -> Fit:
        """The fitted model: the verdict with every further effect."""
        return self.also[-1].model if self.also else self.verdict.fit

    @property
    def in_sample(self) -> bool:
        """The verdict is judged on its fit records (a defect seen once)."""
        return self.verdict.in_sample

    def judged_records(self) -> list:
        """The records the verdict is judged on: the hold-out records, or in sample the runs."""
        if self.in_sample and self.judgement is not None:
            return list(self.judgement.records)
        return [p for p in self.pieces if p.role == "holdout"]

    @property
    def ratio(self) -> float:
        return self.after / self.before if self.before > 0 else 1.0

    def fit_of(self, effect: str) -> Fit:
        """The fitted hypothesis of one effect."""
        return next(h.fit for h in self.hypotheses if h.effect == effect)

    def model_spectra(self, record: Record, effect: str | None = None) -> np.ndarray:
        """Model PSD of a record on the band bins (baseline for ``none``, default the
        fitted model: the verdict with every further effect), (n_channels, n_band)."""
        fit = self.fitted if effect is None else self.fit_of(effect)
        return fit.model(self.bank, record)

    def to_dict(self) -> dict:
        """``diagnosis.json`` (format ``monorail-diagnosis/1``)."""
        ch = self.character
        wavelength = ch.wavelength_m
        if wavelength is None and ch.speed_dependence == "unknown":
            wavelength = _explained_wavelength(self.verdict.fit)
        gap = {
            "peaks": [p.as_dict() for p in self.peaks[:MAX_PEAKS]],
            "speed_dependence": ch.speed_dependence,
            "wavelength_m": None if wavelength is None else round(float(wavelength), 4),
            "stationary": bool(ch.stationary),
            "strongest_channel": ch.strongest_channel,
        }
        if ch.constant_hz is not None:
            gap["frequency_hz"] = round(float(ch.constant_hz), 4)
        if ch.paths:
            gap["paths"] = ch.paths
        if ch.transient is not None:
            gap["transient"] = {k: (round(v, 3) if isinstance(v, float) else v) for k, v in ch.transient.items()}
        verdict = self.verdict
        out = {
            "format": FORMAT,
            "dataset": self.dataset,
            "baseline": self.baseline,
            "track_scale": round(float(self.fitted.nuisance.track_scale), 4),
            "noise_floor": {k: float(f"{v:.4g}") for k, v in self.noise_floor.items()},
            "gap": gap,
            "hypotheses": [h.as_dict() for h in self.hypotheses],
            "verdict": {"effect": verdict.effect,
                        "parameters": contract_parameters(verdict.effect, verdict.fit.parameters),
                        **also_entries(self.also)},
            "shrinkage": {
                "metric": METRIC,
                "fit_runs": list(self.fit_runs),
                "holdout_runs": list(self.holdout_runs),
                "before": round(float(self.before), 4),
                "after": round(float(self.after), 4),
                "ratio": round(float(self.ratio), 4),
            },
        }
        details = {h.effect: extra for h in self.hypotheses
                   if (extra := extra_parameters(h.effect, h.fit.parameters))}
        if self.also:
            details["also"] = [{a.effect: extra_parameters(a.effect, a.fit.parameters)} for a in self.also]
        if details:
            out["details"] = details
        if self.confirmation is not None:
            out["confirmation"] = plain(self.confirmation)
        _transient_keys(self, out)
        return out

    def to_json(self, indent: int = 2) -> str:
        """``diagnosis.json`` as text."""
        return json_text(self.to_dict(), indent=indent)


def contract_parameters(effect: str, parameters: dict) -> dict:
    """The parameters of an effect as the output contract names them."""
    keys = CATALOGUE[effect].reported if effect in CATALOGUE else ()
    return {k: v for k, v in plain(parameters).items() if k in keys}


def also_entries(also: list[FurtherEffect]) -> dict:
    """``{"also": [{"effect", "parameters"}, ...]}`` of the further effects; empty (the
    key absent) when there are none."""
    if not also:
        return {}
    return {"also": [{"effect": a.effect, "parameters": contract_parameters(a.effect, a.fit.parameters)}
                     for a in also]}


def extra_parameters(effect: str, parameters: dict) -> dict:
    """What a fit found beyond the contract's parameters."""
    keys = CATALOGUE[effect].reported if effect in CATALOGUE else ()
    return {k: v for k, v in plain(parameters).items() if k not in keys}


def _explained_wavelength(fit: Fit) -> float | None:
    """Wavelength of a spatial verdict: C / n of a wheel order, the span of a beam."""
    p = fit.parameters
    if fit.effect == "wheel_oor":
        return p.get("rolling_circumference_m")
    if fit.effect == "wheel_polygon" and p.get("rolling_circumference_m"):
        return p["rolling_circumference_m"] / p["order"]
    if fit.effect == "beam_span":
        return p.get("span_m")
    return None


# --------------------------------------------------------------------------------------
# input checks
# --------------------------------------------------------------------------------------
def baseline_case(measurement: Measurement, baseline=None) -> Case:
    """The baseline: the manifest's vehicle over the modified class-6 track, or a case.

    Parameters
    ----------
    baseline : Case, str, Path or None
        A case (or its file) to use instead: its vehicle, track spectrum and any
        deterministic features (wheel out-of-round, beam span, local defects).

    Raises
    ------
    CaseError
        An unknown vehicle, an invalid case, a case the linear path cannot use (test-rig
        shaker, measured track profile), or a speed outside the vehicle's range.
    """
    speeds = [float(v) for v in measurement.speeds_kmh]
    if isinstance(baseline, Case):
        case = baseline
    elif baseline is not None:
        case = load_case(baseline)
    else:
        name = measurement.vehicle or DEFAULT_VEHICLE
        vehicle = load_vehicle(name, source=f"{measurement.folder / 'manifest.yaml'}: vehicle")
        _check_speeds(measurement, vehicle.speed_range_kmh, name)
        case = Case.from_dict({
            "format": "monorail-case/1", "name": f"{name} baseline", "vehicle": name,
            "description": "modified FRA class-6 track, wavelengths 0.5-10 m",
            "track": {"class": 6, "wavelength_band_m": [0.5, 10.0], "scale": 1.0},
            "run": {"speeds_kmh": speeds}}, source=f"{name} baseline")
    _check_speeds(measurement, case.vehicle.speed_range_kmh, case.vehicle.name)
    tr = case.track
    if tr.shaker is not None:
        raise CaseError(f"{case.source}: track.shaker: a test-rig shaker baseline cannot explain a track measurement")
    if tr.profile_csv is not None:
        raise CaseError(f"{case.source}: track.profile_csv: the diagnosis needs a track spectrum, "
                        "not a measured profile")
    case.refuse_curved_route("diagnose")
    return case


def _check_speeds(measurement: Measurement, speed_range, vehicle_name: str) -> None:
    lo, hi = speed_range
    for r in measurement.runs:
        if not lo <= r.speed_kmh <= hi:
            raise MeasurementError(f"{measurement.folder / 'manifest.yaml'}: run {r.name}: speed "
                                   f"{r.speed_kmh:g} km/h is outside the speed range {lo:g}-{hi:g} km/h "
                                   f"of vehicle {vehicle_name}")


def usable_channels(measurement: Measurement, case: Case) -> tuple[list[list[str]], list[str], list[str]]:
    """Channels per run the model can produce, their union, and warnings for the others."""
    sensors = case.vehicle.sensors
    per_run, notes = [], []
    for r in measurement.runs:
        keep = []
        for ch in r.channels:
            sensor = ch.rpartition("_")[0]
            if sensor in sensors:
                keep.append(ch)
            else:
                notes.append(f"{r.name}: channel {ch}: vehicle {case.vehicle.name} has no sensor "
                             f"'{sensor}'; ignored")
        if not any(c.startswith("carbody_") and c.endswith("_z") for c in keep):
            raise MeasurementError(f"{measurement.folder / r.name}: no car-body vertical channel the model of "
                                   f"vehicle {case.vehicle.name} can produce (sensors: {', '.join(sensors)})")
        per_run.append(keep)
    union = sorted({c for k in per_run for c in k}, key=_channel_order)
    return per_run, union, notes


def _channel_order(name: str):
    body, place, axis = name.split("_")
    return ({"carbody": 0, "bogie": 1}[body], {"front": 0, "centre": 1, "rear": 2}[place], axis)


# --------------------------------------------------------------------------------------
# the diagnosis
# --------------------------------------------------------------------------------------
def diagnose(measurement, baseline=None, *, effects=EFFECTS, confirm: bool = True,
             dataset: str | None = None) -> Diagnosis:
    """Diagnose a measured data set: which unmodelled effect explains its gap to the model.

    Parameters
    ----------
    measurement : Measurement, str or Path
        A data set (:func:`monorail_exu.files.measurement.read_measurement`) or its folder.
    baseline : Case, str, Path or None
        The baseline model: default the manifest's vehicle (``chongqing-l2`` when it
        names none) over the modified FRA class-6 track (wavelengths 0.5-10 m) at the
        data set's speeds; or a case (file).
    effects : sequence of str
        Effects of the catalogue to try (default all; ``none`` is always tried).
    confirm : bool
        Check the verdict's deterministic part in the time domain (a few simulations).
    dataset : str, optional
        The data set's name as the user gave it (its path), written to diagnosis.json
        and the report; default the folder the measurement was read from.

    Returns
    -------
    Diagnosis

    Raises
    ------
    MeasurementError
        A data set that violates the format, speeds outside the vehicle's range, runs
        too short for the Welch estimate (the message gives the minimum), no car-body
        vertical channel the model can produce.
    CaseError
        An invalid baseline.
    """
    t_start = time.perf_counter()
    timing = {}
    if not isinstance(measurement, Measurement):
        measurement = read_measurement(measurement)
    case = baseline_case(measurement, baseline)
    check_lengths(measurement)
    per_run, channels, notes = usable_channels(measurement, case)
    for note in notes:
        log.warning(note)
        warnings.warn(note, stacklevel=2)
    runs, pieces = records_of(measurement, per_run, channels, case)
    fit_records = [p for p in pieces if p.role == "fit"]
    hold_records = [p for p in pieces if p.role == "holdout"]
    bank = ModelBank(case, channels)
    circ = baseline_circumference(bank, runs[0].speed_kmh)
    c_mean = float(np.mean(list(circ.values())))
    timing["setup"] = time.perf_counter() - t_start

    # 0-1: nuisances, gap map, peaks (twice: the peaks are left out of the scale fit)
    t0 = time.perf_counter()
    every = runs + pieces
    exclusions = {r.name: candidate_exclusions(r, c_mean) for r in every}
    nuisance = fit_nuisance(bank, runs, exclusions)
    peaks = _all_peaks(bank, runs, nuisance)
    exclusions = _exclusions_with_peaks(every, runs, peaks, c_mean)
    nuisance = fit_nuisance(bank, runs, exclusions, track_scale=nuisance.track_scale)
    nuisance, detection, scale_extra = _transient_nuisance(bank, runs, every, exclusions, nuisance)
    models = {r.name: base_model(bank, r, nuisance) for r in runs}
    peaks = _all_peaks(bank, runs, nuisance)
    timing["locate"] = time.perf_counter() - t0

    # 2: characterise
    t0 = time.perf_counter()
    lam_max = case.track.wavelength_band_m[1]
    character = characterise(runs, models, peaks, {r.name: r.speed / lam_max for r in runs})
    tracks = []
    if has_varying_speed(measurement):
        t1 = time.perf_counter()
        character, tracks = characterise_varying_speed(measurement, runs, models, character, case)
        timing["order tracking"] = time.perf_counter() - t1
    timing["characterise"] = time.perf_counter() - t0

    # 3: explain
    ctx = Context(bank, fit_records, hold_records, runs, nuisance, exclusions, character.constant_hz, circ,
                  scale_extra=scale_extra)
    fits = []
    for effect in ["none"] + [e for e in effects if e != "none"]:
        if effect not in FITTERS:
            raise ValueError(f"unknown effect '{effect}' (catalogue: {', '.join(EFFECTS)})")
        t0 = time.perf_counter()
        fit = FITTERS[effect](ctx)
        timing[f"fit {effect}"] = time.perf_counter() - t0
        fits.append(fit)
        log.info("%s: %s (fit objective %.3f dB^2)", effect, fit.parameters, fit.fit_objective)

    # 4: judge on the hold-out records
    before = fits[0].gap(bank, hold_records)
    results = []
    for fit in fits:
        after = before if fit.effect == "none" else fit.gap(bank, hold_records)
        score = 0.0 if before <= 0 else float(np.clip(1.0 - after / before, 0.0, 1.0))
        results.append(HypothesisResult(fit, after, score))
    best = min((h for h in results if h.effect != "none"), key=lambda h: h.gap_after, default=results[0])
    if before < NONE_GAP_DB or best.gap_after > NONE_RATIO * before:
        verdict = results[0]
    else:
        verdict = best
    judgement, results, verdict = _judge_in_time(ctx, runs, detection, fits, results, verdict, timing)
    # an in-sample score is not comparable with the hold-out ones: after them, unless the verdict
    ordered = sorted(results, key=lambda h: (h.in_sample, -h.score, h.gap_after, EFFECTS.index(h.effect)))
    if verdict.effect == "none" or verdict.in_sample:
        ordered = [verdict] + [h for h in ordered if h is not verdict]
    after = verdict.gap_after
    if verdict.in_sample:
        before = judgement.before
    log.info("verdict %s: hold-out gap %.3f -> %.3f dB", verdict.effect, before, after)
    # 5: further effects on top of the verdict (none on an in-sample verdict: nothing is held out)
    also = [] if verdict.in_sample else _further_effects(ctx, verdict, effects, timing)
    if also:
        after = also[-1].gap_after

    diagnosis = Diagnosis(
        dataset=str(measurement.folder) if dataset is None else str(dataset), baseline=_baseline_name(case, baseline),
        track_scale=(also[-1].model if also else verdict.fit).nuisance.track_scale,
        noise_floor={c: float(v) for c, v in zip(channels, nuisance.noise)},
        peaks=peaks, character=character, hypotheses=ordered, verdict=verdict, before=before, after=after,
        fit_runs=[r.name for r in fit_records], holdout_runs=[r.name for r in hold_records],
        runs=runs, pieces=pieces, bank=bank, measurement=measurement, timing_s=timing, warnings=notes, also=also,
        detection=detection, judgement=judgement, orders=tracks)
    if verdict.in_sample:
        diagnosis.fit_runs = diagnosis.holdout_runs = [r.name for r in judgement.records]
    if confirm and verdict.effect != "none":
        t0 = time.perf_counter()
        try:
            from monorail_exu.diagnosis.confirm import confirm_in_time_domain

            diagnosis.confirmation = confirm_in_time_domain(diagnosis)
        except Exception as exc:   # the check is informative: never lose the diagnosis to it
            log.warning("time-domain confirmation failed: %s", exc)
            diagnosis.confirmation = {"method": "failed", "error": str(exc)}
        timing["confirm"] = time.perf_counter() - t0
    timing["total"] = time.perf_counter() - t_start
    return diagnosis


def _further_effects(ctx: Context, verdict: HypothesisResult, effects, timing: dict) -> list[FurtherEffect]:
    """``verdict.also``: effects on top of the verdict (none on a verdict ``none``)."""
    if verdict.effect == "none":
        return []
    t0 = time.perf_counter()
    also = further_effects(ctx, verdict.fit, verdict.gap_after, FITTERS, effects, NONE_GAP_DB, timing)
    timing["further effects"] = time.perf_counter() - t0
    for a in also:
        log.info("also %s %s: hold-out gap %.3f -> %.3f dB", a.effect, a.fit.parameters, a.gap_before, a.gap_after)
    return also


def _baseline_name(case: Case, baseline) -> str:
    if baseline is None:
        return case.vehicle.name
    return case.name


def _all_peaks(bank: ModelBank, runs: list[Record], nuisance) -> list[Peak]:
    peaks = []
    for r in runs:
        peaks += find_peaks(r, base_model(bank, r, nuisance))
    peaks.sort(key=lambda p: -p.excess_db)
    return peaks


def _exclusions_with_peaks(records: list[Record], runs: list[Record], peaks: list[Peak], c_mean: float) -> dict:
    by_run = {}
    for p in peaks:
        by_run.setdefault(p.run, set()).add(round(p.frequency_hz, 3))
    out = {}
    for r in records:
        out[r.name] = candidate_exclusions(r, c_mean, sorted(by_run.get(r.run, ())))
    return out


# --------------------------------------------------------------------------------------
# transients: a local defect found in time
# --------------------------------------------------------------------------------------
def _transient_nuisance(bank: ModelBank, runs: list[Record], records: list[Record], exclusions: dict, nuisance):
    """Search the runs for a transient; with a significant one, refit the nuisances with
    its PSD left out of the track-scale fit and search again at the refitted scale.

    Returns
    -------
    nuisance, detection, scale_extra
        ``scale_extra``: per record name (runs and pieces) the transient's PSD, for
        every later track-scale refit; None without a significant transient (the
        nuisances are then returned unchanged).
    """
    detection = detect_transient(bank, runs, nuisance)
    extra = transient_extra(bank, runs, detection)
    if extra is None:
        return nuisance, detection, None
    nuisance = fit_nuisance(bank, runs, exclusions, track_scale=nuisance.track_scale, extra=extra)
    detection = detect_transient(bank, runs, nuisance)
    log.info("transient in time: %s", detection.as_dict())
    return nuisance, detection, transient_extra(bank, records, detection)


def _judge_in_time(ctx: Context, runs: list[Record], detection: TransientDetection | None, fits: list,
                   results: list, verdict, timing: dict):
    """``local_defect`` judged in time (:func:`.transient_verdict.judge_transient`).

    A defect seen once gets its in-sample hypothesis in place of the one fitted on the
    fit records alone. Where the averaged spectra give ``none`` and both bogies'
    passages hold as evidence, ``local_defect`` becomes the verdict (flagged in sample
    for a defect seen once).

    Returns
    -------
    judgement, results, verdict
    """
    t0 = time.perf_counter()
    judgement = judge_transient(ctx, runs, detection, fits)
    if judgement is None:
        return None, results, verdict
    timing["judge in time"] = time.perf_counter() - t0
    if judgement.in_sample:
        score = 0.0 if judgement.before <= 0 else float(np.clip(1.0 - judgement.after / judgement.before, 0, 1))
        hypothesis = HypothesisResult(judgement.fit, judgement.after, score, in_sample=True)
        results = [hypothesis if h.effect == "local_defect" else h for h in results]
    log.info("local defect in time (%s): gap %.3f -> %.3f dB, evidence %s",
             "in sample" if judgement.in_sample else "held out", judgement.before, judgement.after,
             "holds" if judgement.holds else "fails")
    if verdict.effect == "none" and judgement.holds:
        verdict = next(h for h in results if h.effect == "local_defect")
    return judgement, results, verdict


def _transient_keys(diagnosis: Diagnosis, out: dict) -> None:
    """The keys of a transient in ``diagnosis.json``: ``gap.defect_search`` (a
    significant transient), ``verdict.evidence`` (a ``local_defect`` verdict judged in
    time) and ``shrinkage.in_sample`` (a defect seen once)."""
    det = diagnosis.detection
    if det is not None and det.significant:
        out["gap"]["defect_search"] = det.as_dict()
    if diagnosis.judgement is not None and diagnosis.verdict.effect == "local_defect":
        out["verdict"]["evidence"] = diagnosis.judgement.evidence()
    if diagnosis.in_sample:
        out["shrinkage"]["in_sample"] = True


# --------------------------------------------------------------------------------------
# runs at varying speed (docs/diagnosis-output.md, "Runs at varying speed")
# --------------------------------------------------------------------------------------
def records_of(measurement: Measurement, per_run: list[list[str]], channels: list[str], case: Case
               ) -> tuple[list[Record], list[Record]]:
    """Whole-run and fit / hold-out records; a data set whose runs carry a per-sample speed
    gets :func:`~monorail_exu.diagnosis.records.build_varying_speed_records` (every record
    at its own mean speed, which must lie in the vehicle's speed range)."""
    if not has_varying_speed(measurement):
        return build_records(measurement, per_run, channels)
    runs, pieces = build_varying_speed_records(measurement, per_run, channels)
    lo, hi = case.vehicle.speed_range_kmh
    for r in runs:
        if not lo <= r.speed_kmh <= hi:
            raise MeasurementError(f"{measurement.folder / r.run}: record {r.name}: mean speed {r.speed_kmh:.4g} km/h "
                                   f"is outside the speed range {lo:g}-{hi:g} km/h of vehicle {case.vehicle.name}")
    return runs, pieces


def characterise_varying_speed(measurement: Measurement, runs: list[Record], models: dict,
                               character: Characterisation, case: Case
                               ) -> tuple[Characterisation, list[RunOrders]]:
    """Speed dependence and wavelength from the distance domain
    (:func:`~monorail_exu.diagnosis.order_character.characterise_in_distance`), and every
    run's order spectra (for the report)."""
    tracks, segments = [], {}
    for i, r in enumerate(measurement.runs):
        own = [rec for rec in runs if rec.run_index == i]
        tracks.append(run_orders(measurement, i, own, models))
        segments[r.name] = welch_grid(own[0].fs, len(r.time)).n_segments
    return characterise_in_distance(character, tracks, segments, case.track.wavelength_band_m), tracks
