"""``monitor(fleet, out)``: every recording of a fleet folder analysed, cached, summarised.

1. Find the recordings (:mod:`.discover`, lazily), their identity and content key; a
   folder whose files did not change since the last run is taken from the index unread.
2. Skip, with one line each, what cannot be a recording (a manifest key missing) and
   the duplicates (the same train, car and time: the first in path order is kept).
3. Analyse the recordings not in the cache (``<out>/recordings/<key>.json``) in parallel
   with the studies' executors (:mod:`monorail_exu.studies.executors`: local processes, or
   a Dask cluster), each result stored as soon as it arrives: an interrupted run keeps
   what it finished, and a rerun computes only what is new or changed.
4. Per wheel set the history, trend and state (:mod:`.wheelsets`); the outputs
   (:mod:`.output`): ``monitor.json``, ``fleet.csv``, ``plots/``, ``report.md``.
"""
from __future__ import annotations

import logging
import sys
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from monorail_exu.errors import MonorailError, UsageError
from monorail_exu.monitoring.discover import Index, Recording, walk
from monorail_exu.monitoring.wheelsets import summarise
from monorail_exu.studies.tasks import TaskStore
from monorail_exu.studies.work import TaskError

log = logging.getLogger(__name__)

MONITOR_FORMAT = "monorail-monitor/1"
#: The cache folder inside ``out``.
CACHE = "recordings"
BOGIE_ORDER = ("front", "rear")


@dataclass
class MonitorResult:
    """What :func:`monitor` found and wrote.

    Attributes
    ----------
    document : dict
        ``monitor.json`` as written.
    out : Path
    computed, reused : int
        Recordings analysed by this call, and taken from the cache.
    failed : list of str
        Recordings whose analysis raised an unexpected error (computed again next run).
    wall_s : float
    """

    document: dict
    out: Path
    computed: int = 0
    reused: int = 0
    failed: list = field(default_factory=list)
    wall_s: float = 0.0

    @property
    def wheels(self) -> list[dict]:
        return self.document["wheels"]

    @property
    def skipped(self) -> list[dict]:
        return self.document["skipped"]

    @property
    def thresholds(self) -> dict:
        return self.document["thresholds"]

    def rows(self) -> list[dict]:
        """One row per wheel set: the columns of ``fleet.csv``."""
        from monorail_exu.monitoring.output import fleet_rows

        return fleet_rows(self.document)

    def to_dataframe(self):
        """``fleet.csv``'s rows as a pandas DataFrame."""
        from monorail_exu.frames import optional_import

        return optional_import("pandas").DataFrame(self.rows())

    def __repr__(self) -> str:
        states = {s: sum(1 for w in self.wheels if w["state"] == s) for s in ("alarm", "watch", "ok")}
        return (f"MonitorResult(wheel_sets={len(self.wheels)}, alarm={states['alarm']}, watch={states['watch']}, "
                f"ok={states['ok']}, skipped={len(self.skipped)}, computed={self.computed}, reused={self.reused}, "
                f"out={str(self.out)!r})")

    def _repr_html_(self) -> str:
        import html

        return f"<pre>{html.escape(repr(self))}</pre>"


@dataclass
class _Task:
    key: str
    folder: str
    car: int | None


class _Job:
    """What the studies' executors need of a job: the worker function's arguments per task."""

    @staticmethod
    def task_args(task: _Task) -> tuple:
        return (task.folder, task.car)


def run_recording(folder: str, car: int | None) -> dict:
    """The worker function: :func:`~.work.analyse_recording`, any unexpected error as a
    :class:`~monorail_exu.studies.work.TaskError` (picklable, its traceback as text)."""
    from monorail_exu.monitoring.work import analyse_recording

    try:
        return analyse_recording(folder, car)
    except Exception as exc:
        raise TaskError(f"{type(exc).__name__}: {exc}", traceback.format_exc()) from None


def _thresholds(store: TaskStore, watch_mm, alarm_mm, vehicle: str) -> dict:
    """The thresholds: as given, else derived from ride comfort (cached in the store)."""
    for name, value in (("--watch-mm", watch_mm), ("--alarm-mm", alarm_mm)):
        if value is not None and not (isinstance(value, (int, float)) and value > 0):
            raise UsageError(f"{name}: expected an eccentricity > 0 mm (got {value!r})")
    if watch_mm is not None and alarm_mm is not None:
        if watch_mm > alarm_mm:
            raise UsageError(f"--watch-mm {watch_mm:g} is above --alarm-mm {alarm_mm:g}")
        return {"watch_mm": float(watch_mm), "alarm_mm": float(alarm_mm), "basis": "given (--watch-mm, --alarm-mm)"}
    import hashlib

    from monorail_exu import __version__
    from monorail_exu.monitoring import thresholds as th

    key = hashlib.sha256(f"thresholds {vehicle} {__version__} {th.WATCH_SPERLING} {th.ALARM_SPERLING} "
                         f"{th.SPEED_STEP_KMH}".encode()).hexdigest()
    rec = store.load(key)
    derived = rec["metrics"] if rec is not None else None
    if derived is None:
        derived = th.derive_thresholds(vehicle)
        store.save(key, {"metrics": derived})
    out = dict(derived)
    if watch_mm is not None:
        out["watch_mm"] = float(watch_mm)
        out["basis"] = f"watch_mm given (--watch-mm); alarm_mm: {derived['basis']}"
    if alarm_mm is not None:
        out["alarm_mm"] = float(alarm_mm)
        out["basis"] = f"alarm_mm given (--alarm-mm); watch_mm: {derived['basis']}"
    if out["watch_mm"] > out["alarm_mm"]:
        raise UsageError(f"watch threshold {out['watch_mm']:g} mm is above the alarm threshold "
                         f"{out['alarm_mm']:g} mm")
    return out


def _identity(rec: Recording) -> tuple:
    return (rec.train, rec.car, rec.time.timestamp())


def monitor(fleet, out, watch_mm: float | None = None, alarm_mm: float | None = None,
            workers: int | None = None, scheduler: Any = None, progress: bool = False,
            vehicle: str = "chongqing-l2") -> MonitorResult:
    """Watch a fleet's wheels: every recording below ``fleet`` analysed, summarised per wheel set.

    Parameters
    ----------
    fleet : path
        The fleet folder (recordings at any depth, ``docs/monitoring.md``).
    out : path
        Output folder: ``monitor.json``, ``fleet.csv``, ``plots/``, ``report.md`` and the
        cache ``recordings/`` (reused by the next run). It must not hold the fleet.
    watch_mm, alarm_mm : float, optional
        Thresholds, mm (default derived from ride comfort, :mod:`.thresholds`).
    workers : int, optional
        Local worker processes (default all cores; 1: in this process).
    scheduler : str or distributed.Client, optional
        A Dask scheduler address (``tcp://host:8786``) or client: the recordings run there.
    progress : bool
        A progress bar on stderr (on a terminal).
    vehicle : str
        The vehicle the default thresholds are derived for.

    Returns
    -------
    MonitorResult

    Raises
    ------
    UsageError
        A fleet folder that does not exist, an ``out`` that holds it, bad thresholds.
    """
    from monorail_exu.files.results import refuse_unsafe_out
    from monorail_exu.studies.executors import connect_dask, cpu_count, run_dask, run_in_process, run_pool

    t0 = time.perf_counter()
    fleet_text = str(fleet)
    fleet, out = Path(fleet), Path(out)
    if not fleet.is_dir():
        raise UsageError(f"{fleet_text}: fleet folder not found (a folder of recordings)")
    refuse_unsafe_out(out, [("fleet folder", fleet)])
    store = TaskStore(out / CACHE)
    thresholds = _thresholds(store, watch_mm, alarm_mm, vehicle)
    index = Index(out / CACHE / "index.json")

    recordings: list[Recording] = []
    skipped: list[dict] = []
    seen: dict[tuple, str] = {}
    present: set[str] = set()
    for folder in walk(fleet, exclude=out):
        rec = index.recording(fleet, folder)
        present.add(rec.path)
        if rec.problem is not None:
            skipped.append({"path": rec.path, "reason": rec.problem})
            continue
        ident = _identity(rec)
        if ident in seen:
            skipped.append({"path": rec.path, "reason": f"duplicate of {seen[ident]} (same train, car and "
                                                         f"recorded_at)"})
            continue
        seen[ident] = rec.path
        recordings.append(rec)

    results: dict[str, dict] = {}
    pending: list[_Task] = []
    for rec in recordings:
        cached = store.load(rec.key)
        if cached is not None:
            results[rec.key] = cached["metrics"]
        elif all(t.key != rec.key for t in pending):
            pending.append(_Task(rec.key, str(rec.folder), rec.car))
    reused = len(recordings) - len(pending)
    log.info("monitor %s: %d recordings, %d in the cache, %d to analyse", fleet_text, len(recordings), reused,
             len(pending))
    failed: list[str] = []
    bar = None

    def open_bar() -> None:
        nonlocal bar
        if bar is None:
            from tqdm.auto import tqdm

            bar = tqdm(total=len(pending), unit="recording", desc="monitor", file=sys.stderr,
                       disable=None if progress else True, dynamic_ncols=True)

    def on_result(task: _Task, metrics, error, tb) -> None:
        open_bar()
        if metrics is not None:
            store.save(task.key, {"key": task.key, "folder": task.folder, "metrics": metrics})
            results[task.key] = metrics
        else:
            failed.append(task.folder)
            log.warning("monitor: %s: analysis failed: %s", task.folder, (error or "").splitlines()[0])
        bar.update(1)

    n_workers = workers if workers is not None else cpu_count()
    if n_workers is not None and n_workers < 1:
        raise UsageError(f"--workers: expected a number >= 1 (got {n_workers})")
    dask = None
    try:
        if not pending:
            pass
        elif scheduler is not None:
            dask = connect_dask(scheduler)
            open_bar()
            run_dask(_Job, pending, on_result, dask, function=run_recording)
        elif n_workers == 1 or len(pending) == 1:
            open_bar()
            run_in_process(_Job, pending, on_result, function=run_recording)
        else:
            run_pool(_Job, pending, on_result, min(n_workers, len(pending)), open_bar, function=run_recording)
    finally:
        if bar is not None:
            bar.close()
        if dask is not None:
            dask.close()
        try:
            index.save(present)
        except MonorailError as exc:   # the results are kept; the next run hashes the files again
            log.warning("%s", exc)

    document = assemble(fleet_text, thresholds, recordings, results, skipped, failed)
    from monorail_exu.monitoring.output import write_outputs

    write_outputs(out, document)
    return MonitorResult(document, out, computed=len(pending) - len(failed), reused=reused, failed=failed,
                         wall_s=time.perf_counter() - t0)


def assemble(fleet_text: str, thresholds: dict, recordings: list[Recording], results: dict, skipped: list,
             failed: list) -> dict:
    """``monitor.json``'s document from the recordings' results (deterministic: sorted)."""
    sets: dict[tuple, list[dict]] = {}
    skipped = list(skipped)
    for rec in recordings:
        res = results.get(rec.key)
        if res is None:
            if str(rec.folder) in failed:
                skipped.append({"path": rec.path, "reason": "analysis failed (see the warning; computed again "
                                                            "on the next run)"})
            continue
        if "skipped" in res:
            skipped.append({"path": rec.path, "reason": res["skipped"]})
            continue
        for car, r in res["cars"].items():
            for bogie in BOGIE_ORDER:
                entry = {"recorded_at": rec.recorded_at, "eccentricity_mm": None, "orders_mm": None,
                         "speed_kmh": r.get("speed_kmh"), "path": rec.path}
                if "error" in r:
                    entry["note"] = r["error"]
                else:
                    b = r["bogies"][bogie]
                    if b["orders_mm"] is None:
                        entry["note"] = b["note"]
                    else:
                        entry["orders_mm"] = b["orders_mm"]
                        entry["eccentricity_mm"] = b["orders_mm"].get("1")
                sets.setdefault((rec.train, int(car), bogie), []).append((rec.time.timestamp(), rec.path, entry))
    wheels = []
    for (train, car, bogie) in sorted(sets, key=lambda k: (k[0], k[1], BOGIE_ORDER.index(k[2]))):
        history = [e for _, _, e in sorted(sets[(train, car, bogie)], key=lambda x: (x[0], x[1]))]
        s = summarise(history, thresholds["watch_mm"], thresholds["alarm_mm"])
        wheels.append({"train": train, "car": car, "bogie": bogie, "state": s["state"],
                       "eccentricity_mm": s["eccentricity_mm"], "trend_mm_per_30d": s["trend_mm_per_30d"],
                       "alarm_expected": s["alarm_expected"], "level_mm": s["level_mm"],
                       "recordings": len(history), "history": history})
    skipped.sort(key=lambda x: x["path"])
    return {"format": MONITOR_FORMAT, "fleet": fleet_text, "thresholds": thresholds, "wheels": wheels,
            "skipped": skipped}
