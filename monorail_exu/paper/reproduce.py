"""The wheel out-of-round study reproduced: the stages in order, and every file written.

The study's field data is not public. Its counterpart here is a *synthetic field
test*: the project's own model of the 6 mm out-of-round case, run over another
track seed, with sensor noise added. Every figure and table that the study draws
from measurements says so in its title and in ``results/paper/README.md``.

``--quick`` uses short runs, coarse grids and the linear frequency-domain path for
the sweeps (Figs. 10 and 14); the full reproduction runs every sweep in the time
domain. Both write the same files.
"""
from __future__ import annotations

import logging
import os
from pathlib import Path

from matplotlib.figure import Figure

from monorail_exu.analysis.sperling import sperling_index
from monorail_exu.errors import UsageError
from monorail_exu.files.atomic import atomic_write_text, output_error, save_figure
from monorail_exu.files.locks import holder, try_lock
from monorail_exu.files.measurement import write_measurement
from monorail_exu.files.plain import write_json
from monorail_exu.files.results import check_target, staged_folder
from monorail_exu.files.tables import write_columns, write_rows
from monorail_exu.paper.conclusions import conclusions_table, variant_verdicts, verdict_inputs
from monorail_exu.paper.field_test import synthetic_field_test
from monorail_exu.paper.figures import (
    fig02_irregularity,
    fig04_compare,
    fig05_weight,
    fig06_stft,
    fig09_methods,
    fig10_plot,
    fig11_plot,
    fig12_plot,
    fig13_plot,
    fig14_plot,
    spectra_panels,
)
from monorail_exu.paper.picket_fence import segment_table
from monorail_exu.paper.reading_figures import fig10_readings_plot, fig12_readings_plot, fig14_readings_plot
from monorail_exu.paper.reading_sweeps import (
    fig10_readings,
    fig12_seeds,
    fig12_summary,
    fig14_seeds,
    fig14_summary,
    sensitivity_table,
)
from monorail_exu.paper.readme import collect_facts, paper_readme
from monorail_exu.paper.settings import FIELD_TEST_SEED, SPEEDS_KMH, Reproduction, Settings, base_case, without_oor
from monorail_exu.paper.sweeps import fig10_sweep, fig14_sweep
from monorail_exu.paper.tables import liftoff_eccentricity_mm, table2_sperling, table3_wavelength, table4_frequency
from monorail_exu.paper.two_dof import two_dof_parameters
from monorail_exu.paper.variant_sweeps import variant_sweeps
from monorail_exu.simulation.run import simulate_run

log = logging.getLogger(__name__)


def _write_csv(path: Path, rows: list[dict] | dict) -> None:
    if isinstance(rows, dict):   # columns of equal length
        write_columns(path, rows, fmt="%.9g")
    else:
        write_rows(path, rows, float_format="%.6g")


def _save(fig: Figure, path: Path) -> None:
    save_figure(fig, path, dpi=110)


def cache_folder(out: str | Path, quick: bool = False) -> Path:
    """The task cache of a reproduction into ``out``: ``.<name>-cache[-quick]`` beside it
    (the studies' finished tasks: an interrupted reproduction resumes from it)."""
    out = Path(out).resolve()
    return out.parent / f".{out.name}-cache{'-quick' if quick else ''}"


def reproduce(out: str | Path = "results/paper", quick: bool = False, workers: int | None = None,
              force: bool = False) -> Reproduction:
    """Compute and write every figure and table of the study into ``out``.

    Parameters
    ----------
    out : path
        Target folder (replaced as a whole when complete; nothing half-written).
    quick : bool
        Short runs (10 s), and the linear frequency-domain path for the sweeps.
    workers : int, optional
        Worker processes of the sweeps (default: all cores).
    force : bool
        Replace a non-empty ``out`` (the committed ``results/paper/`` among them).

    Returns
    -------
    Reproduction
        The data behind the figures.

    Raises
    ------
    CaseError
        ``out`` is not empty and ``force`` is not set (before any work).
    UsageError
        ``out`` is the working folder or a parent of it, or a symbolic link; or another
        reproduction is using the same task cache.
    """
    out = Path(out)
    check_target(out, force)   # before the minutes of work, not after
    cache = cache_folder(out, quick)
    try:
        cache.mkdir(parents=True, exist_ok=True)
        lock = try_lock(cache / ".lock", text=f"process {os.getpid()}\n")
    except OSError as exc:
        raise output_error(cache, exc, "cannot create the task cache") from None
    if lock is None:
        raise UsageError(f"--out {out}: another reproduction is using its task cache {cache} "
                         f"({holder(cache / '.lock') or 'a running process'}); wait for it to finish")
    with lock:
        return _reproduce(out, Settings(quick=quick, workers=workers, cache=cache), force)


def _reproduce(out: Path, settings: Settings, force: bool) -> Reproduction:
    """The stages of :func:`reproduce`, holding the lock of its task cache."""
    rep = Reproduction(settings)
    case = base_case(settings)
    log.info("synthetic field test")
    rep.field_test = synthetic_field_test(settings)
    log.info("simulations with and without out-of-round")
    rep.oor = {v: simulate_run(case, v) for v in SPEEDS_KMH}
    rep.baseline = {v: simulate_run(without_oor(case), v) for v in SPEEDS_KMH}
    rep.method2 = simulate_run(case.with_overrides({"wheels.method": "radius_deviation"}), 60.0)
    rep.tables["table2_sperling"] = table2_sperling(rep.field_test)
    rep.tables["table3_wavelength"] = table3_wavelength(rep.field_test)
    rep.tables["table4_frequency"] = table4_frequency(rep.field_test, rep.oor)
    params = two_dof_parameters(case, 60.0)
    rep.tables["table5_parameters"] = params
    rep.tables["fig12_sperling"] = [
        {"speed_kmh": v,
         "sperling_with_oor": round(float(sperling_index(rep.oor[v].response["carbody_front_z"], 200.0)), 3),
         "sperling_without_oor": round(float(sperling_index(rep.baseline[v].response["carbody_front_z"], 200.0)), 3)}
        for v in SPEEDS_KMH]
    log.info("eccentricity sweep (%s)", settings.sweep_mode)
    rep.tables["fig10_eccentricity"] = fig10_sweep(settings)
    rep.facts["liftoff_mm"] = {v: round(liftoff_eccentricity_mm(case, v), 2) for v in SPEEDS_KMH}
    log.info("parameter scalings (%s)", settings.sweep_mode)
    rep.tables["fig14_scaling"] = fig14_sweep(settings)
    log.info("every reading of the runout (%s)", settings.sweep_mode)
    rep.tables["fig10_readings"] = fig10_readings(settings)
    rep.tables["fig12_readings_seeds"] = fig12_seeds(settings)
    rep.tables["fig12_readings"] = fig12_summary(rep.tables["fig12_readings_seeds"], settings.sweep_mode)
    rep.tables["fig14_readings_seeds"] = fig14_seeds(settings, rep.tables["fig14_scaling"])
    rep.tables["fig14_readings"] = fig14_summary(rep.tables["fig14_readings_seeds"], settings.sweep_mode)
    rep.tables["sperling_segments"] = segment_table(rep.field_test, rep.oor, settings.duration_s)
    log.info("modelling variants (%s)", settings.sweep_mode)
    rep.variants = variant_sweeps(settings)
    rep.tables["sensitivity"] = sensitivity_table(rep.tables["fig12_readings"], rep.variants)
    inputs = verdict_inputs(rep)
    rep.tables["conclusions"] = conclusions_table(inputs)
    rep.facts["variant_verdicts"] = variant_verdicts(inputs)
    collect_facts(rep, case)
    log.info("figures, tables and the diagnosis of the synthetic field test")

    with staged_folder(out, force=force) as tmp:
        fig, data = fig02_irregularity(case)
        _save(fig, tmp / "fig02.png")
        _write_csv(tmp / "fig02_irregularity.csv", data)
        _save(fig04_compare(rep.field_test, rep.baseline), tmp / "fig04.png")
        fig, data = fig05_weight()
        _save(fig, tmp / "fig05.png")
        _save(fig06_stft(rep.field_test), tmp / "fig06.png")
        _save(spectra_panels(rep.field_test, "carbody_front_z",
                              "Fig. 7: vertical car-body acceleration, synthetic field test"), tmp / "fig07.png")
        _save(spectra_panels(rep.field_test, "bogie_front_z",
                              "Fig. 8: vertical bogie acceleration, synthetic field test"), tmp / "fig08.png")
        _save(fig09_methods(rep.oor[60.0], rep.method2), tmp / "fig09.png")
        _save(fig10_plot(rep.tables["fig10_eccentricity"], rep.facts["liftoff_mm"]), tmp / "fig10.png")
        _save(fig11_plot(rep.tables["table4_frequency"]), tmp / "fig11.png")
        _save(fig12_plot(rep.tables["fig12_sperling"]), tmp / "fig12.png")
        _save(fig13_plot(params, case, 60.0), tmp / "fig13.png")
        _save(fig14_plot(rep.tables["fig14_scaling"]), tmp / "fig14.png")
        _save(fig10_readings_plot(rep.tables["fig10_readings"]), tmp / "fig10_readings.png")
        _save(fig12_readings_plot(rep.tables["fig12_readings"]), tmp / "fig12_readings.png")
        _save(fig14_readings_plot(rep.tables["fig14_readings"]), tmp / "fig14_readings.png")
        for name, rows in rep.tables.items():
            _write_csv(tmp / f"{name}.csv", rows)
        write_measurement(tmp / "field_test", [rep.field_test[v] for v in SPEEDS_KMH], vehicle="chongqing-l2",
                          description="synthetic field test: the 6 mm out-of-round model over track seed "
                                      f"{FIELD_TEST_SEED} with white sensor noise (stand-in for the study's data)")
        _diagnose_field_test(rep, tmp, Path(out))
        write_json(tmp / "facts.json", rep.facts)
        atomic_write_text(tmp / "README.md", paper_readme(rep))
    return rep


def _diagnose_field_test(rep: Reproduction, folder: Path, out: Path) -> None:
    """Diagnose the written synthetic field test from its data alone, into ``diagnosis/``.

    ``folder`` is the staging folder being written, ``out`` the results folder as the
    user gave it: the diagnosis names the data set ``out/field_test``.
    """
    from monorail_exu.diagnosis import diagnose, write_diagnosis
    from monorail_exu.files.measurement import read_measurement

    d = diagnose(read_measurement(folder / "field_test"), dataset=str(out / "field_test"))
    write_diagnosis(d, folder / "diagnosis")
    out = d.to_dict()
    rep.facts["diagnosis"] = {"effect": out["verdict"]["effect"], "parameters": out["verdict"]["parameters"],
                              "ratio": out["shrinkage"]["ratio"]}


