"""Running a study: compute the tasks not in the cache, write the table and the plots."""
from __future__ import annotations

import logging
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from monorail_exu import __version__
from monorail_exu.errors import CaseError
from monorail_exu.files.atomic import atomic_write_text
from monorail_exu.studies.executors import (
    DaskConnection,
    connect_dask,
    cpu_count,
    run_dask,
    run_in_process,
    run_pool,
)
from monorail_exu.studies.folder import (
    PARTIAL_TABLE,
    check_study_folder,
    default_study_out,
    lock_study_folder,
    withdraw_table,
    write_partial_table,
    write_resolved,
    write_table,
)
from monorail_exu.studies.study import Study, Task
from monorail_exu.studies.table import table_columns, table_text, task_rows, timing_rows, timings_text
from monorail_exu.studies.tasks import TaskStore

log = logging.getLogger(__name__)

#: The partial table is rewritten after this many finished tasks.
CSV_EVERY = 10


@dataclass
class StudyResult:
    """Rows of a study run and where they were written.

    Attributes
    ----------
    study : Study
    rows : list of dict
        One per task, in the study's order: ``variant``, ``group``, each varied key,
        ``speed_kmh``, every metric but the wall times, ``error`` (empty when the task
        succeeded) and ``task`` (its key): the rows of ``study.csv``.
    failed : list of dict
        ``variant``, ``speed_kmh``, ``task`` and ``error`` of every failed task.
    out : Path
        The results folder.
    computed : int
        Tasks computed by this call (the others were found in ``out/tasks``).
    reused : int
        Tasks loaded from earlier runs.
    wall_s : float
        Wall time of this call, s.
    plots : list of Path
        The plot files written (none for a study without one-at-a-time keys), and the files of
        the study's ``figures:`` (from the tasks that succeeded).
    timings : list of dict
        Per task that succeeded: ``variant``, ``speed_kmh``, its wall times
        (``solver_wall_s``, ``task_wall_s``, s; time mode also ``real_time_factor``)
        and ``task``: the rows of ``timings.csv``.
    """

    study: Study
    rows: list[dict]
    failed: list[dict]
    out: Path
    computed: int = 0
    reused: int = 0
    wall_s: float = 0.0
    plots: list[Path] = field(default_factory=list)
    timings: list[dict] = field(default_factory=list)

    def table(self) -> list[dict]:
        """The rows (one dict per task)."""
        return self.rows

    @property
    def columns(self) -> list[str]:
        return table_columns(self.study, self.rows)

    def to_csv(self, path: str | Path) -> Path:
        """Write the rows as CSV (atomically); return the path."""
        path = Path(path)
        atomic_write_text(path, table_text(self.study, self.rows))
        return path



def run_study(study: Study, out: str | Path | None = None, workers: int | None = None,
              scheduler: Any = None, progress: bool = True,
              plot_metrics: Sequence[str] | None = None) -> StudyResult:
    """Run every task of a study that has not been computed yet; write the results.

    Finished tasks are stored one by one in ``<out>/tasks/<key>.json``; a task found
    there is not computed again, so an interrupted study resumes where it stopped
    and a changed study computes only its new tasks. A task that fails is recorded
    in ``<out>/tasks/<key>.error.json``, reported in the ``error`` column and in
    :attr:`StudyResult.failed`, does not stop the others, and is retried on the
    next run.

    Parameters
    ----------
    study : Study
        From :func:`load_study` or :meth:`Study.from_cases`.
    out : path, optional
        Results folder (default ``results/<study name>/``); an existing folder of the
        same study is reused. It receives ``tasks/``, ``study.resolved.yaml``,
        ``study.partial.csv`` (the tasks finished so far, rewritten after every 10
        and when the run stops early), ``study.csv`` (only once every task has been
        computed; the partial table is then removed; the same byte for byte on a rerun,
        a resumed run and any number of workers), ``timings.csv`` (the tasks' wall
        times), ``plots/`` and ``.lock`` (held while the study runs: a second study
        into the same folder is refused).
    workers : int, optional
        Local worker processes (default: all cores); 1 runs in this process.
    scheduler : str or distributed.Client, optional
        Address of a Dask distributed scheduler (``tcp://host:8786``) or a client:
        the tasks run on that cluster instead of local processes. Needs the ``dask``
        extra. The scheduler is reached (within
        :data:`~monorail_exu.studies.executors.CONNECT_TIMEOUT_S`) before anything
        is written.
    progress : bool
        Progress bar (tasks done / total, rate, remaining time) on stderr.
    plot_metrics : sequence of str, optional
        Metrics plotted against each one-at-a-time key (default
        :data:`monorail_exu.studies.plots.DEFAULT_METRICS`); empty: no plots. A
        study without one-at-a-time keys (``grid`` only) has no plots.

    Returns
    -------
    StudyResult

    Raises
    ------
    CaseError
        Bad arguments, an unavailable mode or scheduler, a folder of another study;
        nothing is written.
    UsageError
        ``out`` is the working folder or a parent of it, a symbolic link, a folder
        that holds the study's files or files a study does not write, or a folder
        another study is running into; nothing is written.
    KeyboardInterrupt
        Re-raised after pending tasks are cancelled; every finished task is kept.
    """
    t0 = time.perf_counter()
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise CaseError(f"--workers: expected a whole number of at least 1 (got {workers!r})")
    if study.mode == "linear":
        import importlib.util

        if importlib.util.find_spec("monorail_exu.linear.path") is None:
            raise CaseError(f"{study.source}: mode: 'linear' needs monorail_exu.linear.path, "
                            f"which is not available in this installation")
        for case in study.cases or [study.base]:   # the linear path is a straight-beam tool
            case.refuse_curved_route("a study in mode: linear (the linear path)")
            case.refuse_guideway("a study in mode: linear (the linear path)")
    out = Path(out) if out is not None else default_study_out(study)
    check_study_folder(out, study)
    dask = connect_dask(scheduler) if scheduler is not None else None
    try:
        with lock_study_folder(out):
            result = _run(study, out, workers, dask, progress, t0)
            _write_plots(result, plot_metrics)
    finally:
        if dask is not None:
            dask.close()
    if result.failed:
        log.warning("study %s: %d of %d tasks failed", study.name, len(result.failed), len(result.rows))
    result.wall_s = time.perf_counter() - t0
    return result


def _write_plots(result: StudyResult, plot_metrics: Sequence[str] | None) -> None:
    """The sensitivity plots of a study with one-at-a-time keys and its ``figures:`` (see :func:`run_study`)."""
    from monorail_exu.studies.plots import DEFAULT_METRICS, write_study_plots

    metrics_to_plot = list(DEFAULT_METRICS if plot_metrics is None else plot_metrics)
    keys = result.study.one_at_a_time_keys
    if metrics_to_plot and keys:
        result.plots = write_study_plots(result.rows, keys, result.out / "plots", metrics_to_plot)
    if result.study.figures:
        from monorail_exu.studies.figures import write_study_figures

        result.plots += write_study_figures(result.rows, result.study.figures, result.out / "plots",
                                            result.study)


def _run(study: Study, out: Path, workers: int | None, dask: DaskConnection | None, progress: bool,
         t0: float) -> StudyResult:
    """Compute the missing tasks and write the folder but the plots (see :func:`run_study`)."""
    from tqdm.auto import tqdm

    store = TaskStore(out / "tasks")
    tasks = study.tasks()
    write_resolved(out, study, tasks)

    records: dict[str, dict] = {}
    errors: dict[str, dict] = {}
    first_task: dict[str, Task] = {}
    for t in tasks:
        first_task.setdefault(t.key, t)
        if t.key not in records:
            rec = store.load(t.key)
            if rec is not None:
                records[t.key] = rec
    pending = [first_task[k] for k in first_task if k not in records]
    reused = len(first_task) - len(pending)
    log.info("study %s: %d tasks (%d unique), %d found in %s, %d to compute", study.name, len(tasks),
             len(first_task), reused, store.folder, len(pending))
    if pending:
        withdraw_table(out)

    def write_partial() -> None:
        write_partial_table(out, table_text(study, task_rows(study, tasks, records, errors)))

    finished = 0
    bar = None

    def open_bar() -> None:
        nonlocal bar
        if bar is None:
            bar = tqdm(total=len(pending), unit="task", desc=study.name, file=sys.stderr,
                       disable=None if progress else True, dynamic_ncols=True, smoothing=0.05)

    def on_result(task: Task, metrics: dict | None, error: str | None, tb: str) -> None:
        nonlocal finished
        open_bar()
        variant = study.variants[task.variant]
        record = {"key": task.key, "study": study.name, "variant": variant["label"],
                  "changes": variant["changes"], "parameters": variant["parameters"],
                  "speed_kmh": task.speed_kmh, "mode": study.mode, "package_version": __version__,
                  "finished": time.strftime("%Y-%m-%dT%H:%M:%S%z")}
        if metrics is not None:
            record["metrics"] = metrics
            store.save(task.key, record)
            records[task.key] = record
        else:
            record["error"] = error
            record["traceback"] = tb
            store.save(task.key, record, error=True)
            errors[task.key] = record
            log.warning("study %s: task %s at %g km/h failed: %s", study.name, variant["label"],
                        task.speed_kmh, error.splitlines()[0] if error else "")
            bar.set_postfix_str(f"{len(errors)} failed")
        finished += 1
        bar.update(1)
        if finished % CSV_EVERY == 0:
            write_partial()

    n_workers = workers if workers is not None else cpu_count()
    try:
        if not pending:
            pass
        elif dask is not None:
            open_bar()
            run_dask(study, pending, on_result, dask)
        elif n_workers == 1 or len(pending) == 1:
            open_bar()
            run_in_process(study, pending, on_result)
        else:
            # the pool's processes are forked before the progress bar's thread exists
            run_pool(study, pending, on_result, min(n_workers, len(pending)), open_bar)
    except BaseException as exc:
        if bar is not None:
            bar.close()
        try:
            write_partial()
        except Exception as error:  # e.g. the disk is full; the tasks are kept
            log.warning("%s: not written (%s)", out / PARTIAL_TABLE, error)
        if isinstance(exc, KeyboardInterrupt):   # the command line says it in one line of its own
            log.info("study %s interrupted: %d of %d tasks finished are kept in %s", study.name,
                     len(records), len(first_task), store.folder)
        raise
    if bar is not None:
        bar.close()

    rows = task_rows(study, tasks, records, errors)
    timings = timing_rows(study, tasks, records)
    write_table(out, table_text(study, rows), timings_text(timings))
    failed = [{"variant": r["variant"], "speed_kmh": r["speed_kmh"], "task": r["task"],
               "error": errors[r["task"]]["error"]} for r in rows if r["error"]]
    return StudyResult(study, rows, failed, out, computed=finished, reused=reused,
                       wall_s=time.perf_counter() - t0, timings=timings)
