"""The diagnosis of a measured data set against its baseline model.

``diagnose(measurement)`` runs its steps (``docs/diagnosis-output.md``), each in the room
of the package that does that job:

0. Records. Every run (or its pieces at varying speed) with its Welch PSD, and the fit /
   hold-out records (:mod:`.records`); the baseline and the channels it can produce
   (:mod:`.baseline`); the model's expected spectra (:mod:`.expected`).
1. Locate. Per-channel noise floor and the track scale of the baseline; the Welch PSD of
   every run and channel against the baseline's model PSD on the same bins; significant
   excess peaks (:mod:`.gap`).
2. Characterise. Speed dependence of the strongest peak (in the distance domain for runs
   at varying speed), stationarity, transmission paths (:mod:`.gap.characterise`,
   :mod:`.gap.distance`).
3. Explain. Every effect of the catalogue added to the baseline and fitted on the FIT
   records (:mod:`.effects`).
4. Judge. The gap metric on the HOLD-OUT records: the verdict is the effect that
   shrinks it most, or ``none`` when nothing beats the noise (:mod:`.verdict.judge`).
5. Further effects. Forward selection of effects on top of the verdict, each kept if it
   shrinks the hold-out gap left before it by at least 30 % (``verdict.also``,
   :mod:`.verdict.further`); ``shrinkage.after`` and the fitted spectra are those of the
   model with all of them.

Transients. A local defect adds little to an averaged spectrum; it is searched for in
time (:mod:`.transients.search`, a matched filter over every lag of every run). A
significant one is part of every track-scale fit (its PSD is subtracted from the
measurement there), so that the rough-track explanation does not absorb its energy.
Where the averaged spectra say ``none``, ``local_defect`` is judged in time on its
passage evidence: held out, or in sample for a defect seen once
(:mod:`.transients.judgement`).

Optionally (``confirm=True``) the verdict's deterministic part (its lines or transient)
is simulated in the time domain at every hold-out speed with a smooth track and its
Welch PSD replaces the linear one; the resulting gap is reported beside the linear one
(:mod:`.verdict.confirm`).

``progress=True`` (or the caller's :class:`~.progress.Stages`) counts the steps on a
progress bar on stderr, shown on a terminal only (:mod:`.progress`).
"""
from __future__ import annotations

import logging
import time
import warnings
from dataclasses import dataclass

import numpy as np

from monorail_exu.config.case import Case
from monorail_exu.diagnosis.baseline import baseline_case, baseline_name, usable_channels
from monorail_exu.diagnosis.effects import EFFECTS, FITTERS
from monorail_exu.diagnosis.effects.fitting import Context, baseline_circumference
from monorail_exu.diagnosis.expected.bank import ModelBank
from monorail_exu.diagnosis.gap.characterise import characterise
from monorail_exu.diagnosis.gap.distance import characterise_varying_speed
from monorail_exu.diagnosis.gap.nuisance import base_model, candidate_exclusions, exclusions_with_peaks, fit_nuisance
from monorail_exu.diagnosis.gap.peaks import all_peaks
from monorail_exu.diagnosis.records.band import HeldBand, held_band
from monorail_exu.diagnosis.records.build import check_lengths, records_of
from monorail_exu.diagnosis.records.pieces import has_varying_speed
from monorail_exu.diagnosis.records.record import Record
from monorail_exu.diagnosis.result import Diagnosis
from monorail_exu.diagnosis.transients.search import search_transient
from monorail_exu.diagnosis.verdict.judge import (
    UNEXPLAINED,
    final_verdict,
    judge_hypotheses,
    judge_in_time,
    ranked,
    verdict_also,
)
from monorail_exu.files.measurement import Measurement, read_measurement

log = logging.getLogger(__name__)


@dataclass
class _Setup:
    """What every step works on: the data set, its baseline, its records and the model bank."""

    measurement: Measurement
    case: Case
    channels: list[str]
    notes: list[str]
    runs: list[Record]
    pieces: list[Record]
    bank: ModelBank
    circumference: dict
    bands: list[HeldBand]

    @property
    def fit_records(self) -> list[Record]:
        return [p for p in self.pieces if p.role == "fit"]

    @property
    def holdout_records(self) -> list[Record]:
        return [p for p in self.pieces if p.role == "holdout"]


def diagnose(measurement, baseline=None, *, effects=EFFECTS, confirm: bool = True,
             dataset: str | None = None, progress=False) -> Diagnosis:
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
    progress : bool or Stages
        True: a progress bar of the stages on stderr where it is a terminal
        (:mod:`.progress`); or the caller's :class:`~.progress.Stages` (that also counts
        the report it writes afterwards, and that the caller closes). Default none.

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
    stages, own = _stages(progress, effects, confirm)
    try:
        return _diagnose(measurement, baseline, effects, confirm, dataset, stages)
    finally:
        if own:
            stages.close()


def _stages(progress, effects, confirm: bool):
    """The stages to count: (Stages or Silent, whether ``diagnose`` closes them)."""
    from monorail_exu.diagnosis.progress import Silent, Stages, diagnosis_stages

    if progress is True:
        return Stages(diagnosis_stages(effects, confirm)), True
    if not progress:
        return Silent(), False
    return progress, False


def _diagnose(measurement, baseline, effects, confirm: bool, dataset, stages) -> Diagnosis:
    """:func:`diagnose` with its stages counted on ``stages``."""
    t_start = time.perf_counter()
    timing: dict = {}
    with stages.stage("baseline"):
        s = prepare(measurement, baseline)
    timing["setup"] = time.perf_counter() - t_start
    with stages.stage("gap"):
        t0 = time.perf_counter()
        nuisance, exclusions, detection, scale_extra, models, peaks = locate(s)
        timing["locate"] = time.perf_counter() - t0
        t0 = time.perf_counter()
        character, tracks = _characterise(s, models, peaks, timing)
        timing["characterise"] = time.perf_counter() - t0
    ctx = Context(s.bank, s.fit_records, s.holdout_records, s.runs, nuisance, exclusions, character.constant_hz,
                  s.circumference, scale_extra=scale_extra)
    fits = _explain(ctx, effects, timing, stages)
    with stages.stage("verdict"):
        before, results, verdict = judge_hypotheses(ctx, fits)
        judgement, results, verdict = judge_in_time(ctx, s.runs, detection, fits, results, verdict, timing)
        if verdict.in_sample:
            before = judgement.before
        verdict, also = final_verdict(results, verdict, verdict_also(ctx, verdict, effects, timing), before)
    log.info("verdict %s: hold-out gap %.3f -> %.3f dB", verdict.effect, before,
             also[-1].gap_after if also else verdict.gap_after)
    diagnosis = Diagnosis(
        dataset=str(s.measurement.folder) if dataset is None else str(dataset),
        baseline=baseline_name(s.case, baseline),
        track_scale=(also[-1].model if also else verdict.fit).nuisance.track_scale,
        noise_floor={c: float(v) for c, v in zip(s.channels, nuisance.noise)},
        peaks=peaks, character=character, hypotheses=ranked(results, verdict), verdict=verdict, before=before,
        after=also[-1].gap_after if also else verdict.gap_after,
        fit_runs=[r.name for r in s.fit_records], holdout_runs=[r.name for r in s.holdout_records],
        runs=s.runs, pieces=s.pieces, bank=s.bank, measurement=s.measurement, timing_s=timing, warnings=s.notes,
        also=also, detection=detection, judgement=judgement, orders=tracks, bands=s.bands)
    if verdict.in_sample:
        diagnosis.fit_runs = diagnosis.holdout_runs = [r.name for r in judgement.records]
    if confirm and verdict.effect not in ("none", UNEXPLAINED):
        with stages.stage("time-domain check"):
            _confirm(diagnosis, timing)
    elif confirm:
        stages.skip("time-domain check")
    timing["total"] = time.perf_counter() - t_start
    return diagnosis


def prepare(measurement, baseline) -> _Setup:
    """The data set read and checked, its baseline, channels, records and model bank: the first
    step of :func:`diagnose`, shared with the fleet monitor (:mod:`monorail_exu.monitoring.estimate`)."""
    if not isinstance(measurement, Measurement):
        measurement = read_measurement(measurement)
    case = baseline_case(measurement, baseline)
    check_lengths(measurement)
    per_run, channels, notes = usable_channels(measurement, case)
    for note in notes:
        log.warning(note)
        warnings.warn(note, stacklevel=4)
    bands = [held_band(r, per_run[i], str(measurement.folder / r.name)) for i, r in enumerate(measurement.runs)]
    runs, pieces, left_out = records_of(measurement, per_run, channels, case, [b.top_hz for b in bands])
    for note in left_out:
        log.warning(note)
        warnings.warn(note, stacklevel=4)
    bank = ModelBank(case, channels)
    return _Setup(measurement, case, channels, notes + left_out, runs, pieces, bank,
                  baseline_circumference(bank, runs[0].speed_kmh), bands)


def locate(s: _Setup):
    """Nuisances, gap map and peaks (twice: the peaks are left out of the scale fit), and
    a transient searched in time: the second step of :func:`diagnose` on :func:`prepare`'s result.

    Returns
    -------
    nuisance, exclusions, detection, scale_extra, models, peaks
        ``models``: the baseline's model PSD per run name.
    """
    c_mean = float(np.mean(list(s.circumference.values())))
    every = s.runs + s.pieces
    exclusions = {r.name: candidate_exclusions(r, c_mean) for r in every}
    nuisance = fit_nuisance(s.bank, s.runs, exclusions)
    peaks = all_peaks(s.bank, s.runs, nuisance)
    exclusions = exclusions_with_peaks(every, s.runs, peaks, c_mean)
    nuisance = fit_nuisance(s.bank, s.runs, exclusions, track_scale=nuisance.track_scale)
    nuisance, detection, scale_extra = search_transient(s.bank, s.runs, every, exclusions, nuisance)
    models = {r.name: base_model(s.bank, r, nuisance) for r in s.runs}
    peaks = all_peaks(s.bank, s.runs, nuisance)
    return nuisance, exclusions, detection, scale_extra, models, peaks


def _characterise(s: _Setup, models: dict, peaks: list, timing: dict):
    """The gap's character, in the distance domain for runs at varying speed; (character,
    the runs' order spectra)."""
    lam_max = s.case.track.wavelength_band_m[1]
    character = characterise(s.runs, models, peaks, {r.name: r.speed / lam_max for r in s.runs})
    tracks = []
    if has_varying_speed(s.measurement):
        t1 = time.perf_counter()
        character, tracks = characterise_varying_speed(s.measurement, s.runs, models, character, s.case)
        timing["order tracking"] = time.perf_counter() - t1
    return character, tracks


def _explain(ctx: Context, effects, timing: dict, stages) -> list:
    """Every effect fitted on the FIT records, the baseline (``none``) first."""
    fits = []
    for effect in ["none"] + [e for e in effects if e != "none"]:
        if effect not in FITTERS:
            raise ValueError(f"unknown effect '{effect}' (catalogue: {', '.join(EFFECTS)})")
        t0 = time.perf_counter()
        with stages.stage(f"fit {effect}"):
            fit = FITTERS[effect](ctx)
        timing[f"fit {effect}"] = time.perf_counter() - t0
        fits.append(fit)
        log.info("%s: %s (fit objective %.3f dB^2)", effect, fit.parameters, fit.fit_objective)
    return fits


def _confirm(diagnosis: Diagnosis, timing: dict) -> None:
    """The time-domain check of the verdict, kept with the diagnosis (a failure included)."""
    t0 = time.perf_counter()
    try:
        from monorail_exu.diagnosis.verdict.confirm import confirm_in_time_domain

        diagnosis.confirmation = confirm_in_time_domain(diagnosis)
    except Exception as exc:   # the check is informative: never lose the diagnosis to it
        log.warning("time-domain confirmation failed: %s", exc)
        diagnosis.confirmation = {"method": "failed", "error": str(exc)}
    timing["confirm"] = time.perf_counter() - t0
