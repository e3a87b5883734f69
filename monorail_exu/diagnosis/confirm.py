"""Time-domain check of a verdict with the full nonlinear model (``simulate_run``).

Deterministic effects (wheel out-of-round and polygon, beam span, local defect): the
verdict is written as a case (the baseline vehicle on a *smooth* track plus the fitted
effect) and simulated once per hold-out record, at its speed, sampling rate and length.
The Welch PSD of that response is deterministic, so it needs no averaging: it replaces
the linear model's deterministic part, the linear random part (track at the fitted scale
and the noise floor) is kept, and the gap metric is recomputed on the hold-out records.
This checks the linear superposition at the fitted amplitudes (tyre lift-off, the
nonlinear tyre law, the coherent sum of all lines in the time domain).

Effects that change the vehicle (flexible mode, parameter mismatch): one simulation per
hold-out speed of the fitted vehicle over the baseline track at the fitted scale; its
Welch PSD is one realisation (as random as the measurement), so what is reported is its
gap to the linear model (a consistency check of the linear path, expected about as large
as the metric's floor), not a replacement of the verdict's figure.

Wheel runouts: the fitted complex pattern amplitudes of each bogie (bounce = in-phase
equivalent, pitch, roll, warp) give every tyre its complex runout ``u_j = sum_p E_p
s_pj``.
"""
from __future__ import annotations

import logging
import math

import numpy as np

from monorail_exu.config.case import Case
from monorail_exu.diagnosis.gap import gap_db
from monorail_exu.diagnosis.lines import BOGIES, pattern_vectors
from monorail_exu.diagnosis.locate import Nuisance
from monorail_exu.diagnosis.records import Record
from monorail_exu.diagnosis.spectra import measured_psd
from monorail_exu.simulation.run import simulate_run

log = logging.getLogger(__name__)

#: Run-in of the confirmation simulations, s.
RUN_IN_S = 5.0


def _case_for(diagnosis, changes: dict) -> Case:
    base = diagnosis.bank.base_case
    return base.with_overrides(changes)


def _wheel_changes(diagnosis, fit) -> dict:
    """Case changes that put the fitted runouts (per tyre) and worn radii on the wheels."""
    detail = fit.detail
    E_all = np.array([complex(re, im) for re, im in detail["amplitudes_m"]])
    order = int(detail["order"])
    system = diagnosis.bank.system(None, diagnosis.runs[0].speed_kmh)
    defects, offsets = [], {}
    for k, b in enumerate(BOGIES):
        S = pattern_vectors(system, b)                           # (4, n_tyres)
        u = E_all[4 * k:4 * k + 4] @ S
        c_nom = float(np.mean([c for c, i in zip(system.rolling_circumference, system.driving)
                               if system.tyre_names[i].split("_")[1] == b]))
        dr_mm = (detail["circumference_m"][b] - c_nom) / (2 * math.pi) * 1e3
        for i in system.driving:
            name = system.tyre_names[i]
            if name.split("_")[1] != b:
                continue
            if abs(u[i]) > 1e-9:
                defects.append({"tyres": name, "order": order, "amplitude_mm": float(abs(u[i]) * 1e3),
                                "phase": float(np.angle(u[i]))})
            if abs(dr_mm) > 1e-3:
                offsets[name] = float(dr_mm)
    return {"wheels.out_of_round": defects, "wheels.radius_offset_mm": offsets,
            "wheels.method": "equivalent_irregularity"}


def _run_changes(record: Record, duration_s: float) -> dict:
    step = min(0.002, 1.0 / record.fs)
    return {"run.speeds_kmh": [record.speed_kmh], "run.duration_s": max(10.0, duration_s),
            "run.sample_rate_hz": float(record.fs), "run.run_in_s": RUN_IN_S, "solver.step_s": step}


def _simulated_psd(case: Case, record: Record) -> np.ndarray:
    """Welch PSD (band bins) of a simulation matching a record's speed, rate and slice."""
    t1 = record.t0_s + record.duration_s
    c = case.with_overrides(_run_changes(record, t1))
    r = simulate_run(c, record.speed_kmh).response
    i0 = int(round(record.t0_s * record.fs))
    n = record.grid.n_samples
    out = []
    for ch in record.channels:
        x = np.asarray(r.channels[ch])[i0:i0 + n]
        if x.size < n:
            x = np.concatenate([x, np.zeros(n - x.size)])
        out.append(measured_psd(x, record.fs)[record.grid.band])
    return np.array(out)


def confirm_in_time_domain(diagnosis) -> dict:
    """Re-evaluate the verdict on the hold-out records with ``simulate_run``.

    Returns
    -------
    dict
        ``method`` (what was simulated), ``simulations`` (number of runs), and for a
        deterministic effect ``gap_after_linear`` and ``gap_after_time_domain`` (dB) on
        the hold-out records; for a vehicle change ``consistency_db``, the gap between one
        simulated realisation and the linear model.
    """
    fit = diagnosis.verdict.fit
    holdout = [p for p in diagnosis.pieces if p.role == "holdout"]
    bank = diagnosis.bank
    nuis: Nuisance = fit.nuisance
    if fit.effect in ("wheel_oor", "wheel_polygon", "beam_span", "local_defect"):
        changes = {"track.scale": 0.0}
        if fit.effect in ("wheel_oor", "wheel_polygon"):
            changes.update(_wheel_changes(diagnosis, fit))
        elif fit.effect == "beam_span":
            changes["track.beam_span"] = {"span_m": float(fit.detail["span_m"]),
                                          "amplitude_mm": float(fit.detail["amplitude_m"] * 1e3)}
        items_lin, items_td = [], []
        for r in holdout:
            ch = dict(changes)
            if fit.effect == "local_defect":
                x0 = r.position_origin_m - r.t0_s * r.speed - r.speed * RUN_IN_S
                ch["track.local_defects"] = [{"position_m": float(fit.detail["position_m"]),
                                              "depth_mm": float(fit.detail["depth_m"] * 1e3),
                                              "length_m": float(fit.detail["length_m"])}]
                ch["track.start_position_m"] = float(x0)
            case = _case_for(diagnosis, ch)
            det = _simulated_psd(case, r)
            base = (nuis.track_scale ** 2 * bank.track_band(None, r)[r.channel_index]
                    + nuis.noise[r.channel_index][:, None] + bank.fixed_content(None, r))
            items_td.append((r.band_psd, base + det, r.n_segments))
            items_lin.append((r.band_psd, fit.model(bank, r), r.n_segments))
        return {"method": "deterministic part simulated with simulate_run on a smooth track at every hold-out "
                          "record; linear random part and noise floor kept",
                "simulations": len(holdout),
                "gap_after_linear": round(gap_db(items_lin), 4),
                "gap_after_time_domain": round(gap_db(items_td), 4)}
    # a changed vehicle: one realisation per hold-out speed against the linear model
    changes = dict(fit.changes or {})
    scale = bank.base_case.track.scale * nuis.track_scale
    items = []
    for r in holdout:
        ch = dict(changes)
        ch["track.scale"] = float(scale)
        case = _case_for(diagnosis, ch)
        sim = _simulated_psd(case, r)
        model = fit.model(bank, r) - nuis.noise[r.channel_index][:, None]
        items.append((np.maximum(sim, 1e-300), np.maximum(model, 1e-300), r.n_segments))
    return {"method": "fitted vehicle simulated with simulate_run over the baseline track at the fitted scale "
                      "(one realisation per hold-out record), compared with the linear model",
            "simulations": len(holdout),
            "consistency_db": round(gap_db(items), 4)}
