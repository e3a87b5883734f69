"""The notebook entry: ``mx.run`` and ``mx.study`` with result objects that summarise themselves.

>>> import monorail_exu as mx
>>> res = mx.run("cases/chongqing_oor.yaml", speeds=[60], **{"run.duration_s": 10})
>>> res                     # speeds and key indices with their grade words, no arrays
>>> res.metrics             # the dict of metrics.json
>>> res.to_dataframe()      # time-indexed, one column per channel, units in df.attrs["units"]
>>> res.plot_comfort()      # matplotlib figures

The command line's ``run`` and ``study`` are thin layers on :func:`run` and :func:`study`.
"""
from __future__ import annotations

import html
import os
from pathlib import Path
from typing import Any

from monorail_exu.errors import UsageError


def _changes(speeds, overrides: dict[str, Any]) -> dict[str, Any]:
    """Keyword overrides as dotted case keys (``run__duration_s`` or ``"run.duration_s"``)."""
    changes = {key.replace("__", "."): value for key, value in overrides.items()}
    if speeds is not None:
        if "run.speeds_kmh" in changes:
            raise UsageError("speeds: given twice (speeds= and run.speeds_kmh)")
        changes["run.speeds_kmh"] = [float(speeds)] if isinstance(speeds, int | float) else [float(v) for v in speeds]
    return changes


def resolve_case(case_or_path, speeds=None, **overrides):
    """A :class:`~monorail_exu.config.case.Case` from a case or a case file, with the changes applied.

    Parameters
    ----------
    case_or_path : Case, str or os.PathLike
    speeds : float or sequence of float, optional
        Speeds in km/h (replace ``run.speeds_kmh``).
    **overrides
        Case keys to change, dotted (``**{"run.duration_s": 10}``) or with ``__`` for the dots
        (``run__duration_s=10``); values as in ``--set`` (plain Python values).
    """
    from monorail_exu.config.case import Case, load_case

    changes = _changes(speeds, overrides)
    if isinstance(case_or_path, Case):
        return case_or_path.with_overrides(changes) if changes else case_or_path
    if isinstance(case_or_path, str | os.PathLike):
        return load_case(case_or_path, changes or None)
    raise UsageError(f"case: expected a Case or a case file path, got {type(case_or_path).__name__}")


def run(case_or_path, speeds=None, out: str | os.PathLike | None = None, force: bool = False,
        progress: bool = False, **overrides) -> RunResults:
    """Simulate a case at its speeds.

    Parameters
    ----------
    case_or_path : Case, str or os.PathLike
        A case, or a case file (``format: monorail-case/1``).
    speeds : float or sequence of float, optional
        Speeds in km/h (default: the case's ``run.speeds_kmh``).
    out : path, optional
        Results folder to write (as ``monorail-exu run --out``); None writes nothing.
    force : bool
        Replace a non-empty results folder.
    progress : bool
        A progress bar on a terminal.
    **overrides
        Case keys to change (see :func:`resolve_case`).

    Returns
    -------
    RunResults
    """
    from monorail_exu.simulation.run import run_case

    case = resolve_case(case_or_path, speeds, **overrides)
    return RunResults(run_case(case, out=out, force=force, progress=progress, write=out is not None))


def key_indices(run_metrics: dict) -> list[tuple[str, float, str]]:
    """(label, value, grade words) of a run's key comfort indices: the car body's Sperling W per
    place and direction (GB 5599 grades), EN 12299 N_MV per place (its comfort classes).

    Labels read ``Sperling vertical front``, ``N_MV front``.
    """
    from monorail_exu.analysis.comfort import en12299_comfort_class

    found = []
    for axis, word in (("z", "vertical"), ("y", "lateral")):
        for place in ("front", "centre", "rear"):
            entry = run_metrics["channels"].get(f"carbody_{place}_{axis}", {})
            if "sperling" in entry:
                found.append((f"Sperling {word} {place}", entry["sperling"], entry["sperling_grade"]))
    for place in ("front", "centre", "rear"):
        n_mv = run_metrics.get("en12299_nmv", {}).get(f"carbody_{place}")
        if n_mv is not None:
            found.append((f"N_MV {place}", n_mv, en12299_comfort_class(n_mv)))
    return found


def index_text(label: str, value: float, grade: str) -> str:
    """``Sperling vertical front 4.37 (not acceptable)``."""
    return f"{label} {value:.2f} ({grade})"


class RunResults:
    """The runs of a case: metrics, tables and figures (from :func:`run`).

    Attributes
    ----------
    case : Case
    runs : list of RunResult
        Per speed: the response, tyre forces, lift-off, running safety.
    metrics : dict
        The content of ``metrics.json``.
    out : Path or None
        The results folder, if one was written.
    """

    def __init__(self, result):
        self._result = result
        self.case = result.case
        self.runs = result.runs
        self.metrics = result.metrics
        self.out = result.out

    @property
    def speeds_kmh(self) -> list[float]:
        """Mean speed of each run, km/h."""
        return [float(r.response.speed_kmh) for r in self.runs]

    @property
    def responses(self):
        """The runs' sensor accelerations (:class:`~monorail_exu.response.Response` per speed)."""
        return [r.response for r in self.runs]

    def _run(self, run: int | str | float | None):
        """A run by position, file name or speed (km/h); None: the only run."""
        if run is None:
            if len(self.runs) != 1:
                raise UsageError(f"run: this result holds {len(self.runs)} runs; name one "
                                 f"({', '.join(r.name for r in self.runs)})")
            return self.runs[0]
        if isinstance(run, str):
            for r in self.runs:
                if r.name == run:
                    return r
        elif isinstance(run, int) and not isinstance(run, bool) and -len(self.runs) <= run < len(self.runs):
            return self.runs[run]
        elif isinstance(run, float):
            for r in self.runs:
                if abs(r.response.speed_kmh - run) < 1e-9:
                    return r
        raise UsageError(f"run: no run {run!r} (runs: {', '.join(r.name for r in self.runs)})")

    def to_dataframe(self, run: int | str | float | None = None):
        """The accelerations as a pandas DataFrame (:func:`monorail_exu.frames.response_frame`).

        ``run`` (position, file name or speed in km/h as a float) picks one run; without it a
        case of one speed gives that run, and several speeds one frame indexed by ``run`` and
        ``time``. Units are in ``df.attrs["units"]``.
        """
        from monorail_exu.frames import response_frame, runs_frame

        if run is None and len(self.runs) > 1:
            return runs_frame(self.responses)
        return response_frame(self._run(run).response)

    def to_xarray(self, run: int | str | float | None = None):
        """One run as an xarray Dataset (needs xarray; :func:`monorail_exu.frames.response_dataset`)."""
        from monorail_exu.frames import response_dataset

        return response_dataset(self._run(run if run is not None or len(self.runs) > 1 else 0).response)

    def plot_spectra(self, run: int | str | float = 0):
        """Vertical amplitude spectra of car body and bogies of one run (a matplotlib Figure)."""
        from monorail_exu.simulation.run_plots import plot_run_spectra

        r = self._run(run)
        return plot_run_spectra(r.response, rolling_circumference_m=r.rolling_circumference_m)

    def plot_time_history(self, run: int | str | float = 0, channels: list[str] | None = None):
        """Accelerations against time of one run, one panel per channel (a matplotlib Figure)."""
        from monorail_exu.simulation.history_plots import plot_accelerations

        return plot_accelerations(self._run(run).response, channels)

    def plot_comfort(self):
        """Sperling W and EN 12299 N_MV against speed with the grade bands (a matplotlib Figure)."""
        from monorail_exu.simulation.comfort_plots import plot_comfort_against_speed

        return plot_comfort_against_speed(self.metrics)

    def summary_lines(self) -> list[str]:
        """One line per run: its speed and key indices with their grade words."""
        lines = []
        for r in self.runs:
            entry = self.metrics["runs"][r.name]
            indices = ", ".join(index_text(*k) for k in key_indices(entry))
            lines.append(f"{r.response.speed_kmh:g} km/h: {indices}")
        return lines

    def __repr__(self) -> str:
        speeds = ", ".join(f"{v:g}" for v in self.speeds_kmh)
        head = f"RunResults(case={self.case.name!r}, speeds_kmh=[{speeds}]"
        head += f", out={str(self.out)!r})" if self.out is not None else ")"
        return "\n".join([head] + [f"  {line}" for line in self.summary_lines()])

    def _repr_html_(self) -> str:
        rows = []
        for r in self.runs:
            cells = "".join(f"<td>{v:.2f} <small>({html.escape(g)})</small></td>"
                            for _, v, g in key_indices(self.metrics["runs"][r.name]))
            rows.append(f"<tr><th>{r.response.speed_kmh:g} km/h</th>{cells}</tr>")
        labels = [k for k, _, _ in key_indices(self.metrics["runs"][self.runs[0].name])] if self.runs else []
        head = "".join(f"<th>{html.escape(k)}</th>" for k in labels)
        return (f"<div><b>RunResults</b> case <code>{html.escape(self.case.name)}</code>"
                f"<table><tr><th>speed</th>{head}</tr>{''.join(rows)}</table></div>")


def study(study_or_path, out: str | os.PathLike | None = None, workers: int | None = None,
          scheduler: Any = None, progress: bool = False, plot_metrics=None) -> StudyResults:
    """Run a parameter study (resumable: finished tasks are kept in ``<out>/tasks``).

    Parameters
    ----------
    study_or_path : Study, str or os.PathLike
        A study, or a study file (``format: monorail-study/1``).
    out : path, optional
        Results folder (default ``results/<study name>/``).
    workers, scheduler, progress, plot_metrics
        As :func:`monorail_exu.studies.run.run_study`.

    Returns
    -------
    StudyResults
    """
    from monorail_exu.studies import Study, load_study, run_study

    if isinstance(study_or_path, str | os.PathLike):
        study_or_path = load_study(study_or_path)
    elif not isinstance(study_or_path, Study):
        raise UsageError(f"study: expected a Study or a study file path, got {type(study_or_path).__name__}")
    return StudyResults(run_study(study_or_path, out=out, workers=workers, scheduler=scheduler,
                                  progress=progress, plot_metrics=plot_metrics), study_or_path)


class StudyResults:
    """A study's table, counts and folder (from :func:`study`).

    Attributes
    ----------
    study : Study
    rows : list of dict
        The rows of ``study.csv``.
    out : Path
    computed, reused : int
    failed : list of dict
    wall_s : float
        The study's wall time, s.
    plots : list of Path
        The figures written.
    """

    def __init__(self, result, study):
        self._result = result
        self.study = study
        self.rows = result.rows
        self.out = Path(result.out)
        self.computed, self.reused, self.failed = result.computed, result.reused, result.failed
        self.wall_s = result.wall_s
        self.plots = result.plots

    def to_dataframe(self):
        """``study.csv`` as a pandas DataFrame, read from the written table (the same columns, empty
        cells as NaN; ``study.partial.csv`` where a task failed and the table is not complete)."""
        from monorail_exu.frames import optional_import
        from monorail_exu.studies.folder import PARTIAL_TABLE, TABLE

        table = self.out / TABLE
        return optional_import("pandas").read_csv(table if table.is_file() else self.out / PARTIAL_TABLE)

    def __repr__(self) -> str:
        return (f"StudyResults(study={self.study.name!r}, tasks={len(self.rows)}, variants={len(self.study.variants)}, "
                f"speeds_kmh={list(self.study.speeds_kmh)}, computed={self.computed}, reused={self.reused}, "
                f"failed={len(self.failed)}, out={str(self.out)!r})")

    def _repr_html_(self) -> str:
        return f"<pre>{html.escape(repr(self))}</pre>"


def monitor(fleet: str | os.PathLike, out: str | os.PathLike, watch_mm: float | None = None,
            alarm_mm: float | None = None, workers: int | None = None, scheduler: Any = None,
            progress: bool = False):
    """Watch a fleet's wheels from its in-service recordings (incremental: a rerun reads only what is new).

    ``mx.monitor("fleet/", out="monitor/")`` returns a
    :class:`~monorail_exu.monitoring.run.MonitorResult`: a short repr (wheel sets per state,
    recordings analysed, reused and skipped), ``wheels`` and ``skipped`` as in
    ``monitor.json``, and ``to_dataframe()``, one row per wheel set (the columns of
    ``fleet.csv``).

    Parameters
    ----------
    fleet, out, watch_mm, alarm_mm, workers, scheduler, progress
        As :func:`monorail_exu.monitoring.run.monitor` (thresholds in mm).
    """
    from monorail_exu.monitoring.run import monitor as run_monitor

    return run_monitor(fleet, out, watch_mm=watch_mm, alarm_mm=alarm_mm, workers=workers, scheduler=scheduler,
                       progress=progress)
