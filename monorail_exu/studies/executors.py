"""Running the tasks of a study: in this process, on local processes, or on Dask.

Every executor calls ``on_result(task, metrics, error, traceback_text)`` once per
task as it finishes. Local processes are forked on Linux; if one dies, the
unfinished tasks run again in a new pool. On a Dask distributed cluster the
workers must have monorail-exu installed (:func:`~monorail_exu.studies.work.run_task`
is sent by reference).
"""
from __future__ import annotations

import logging
import multiprocessing
import os
import re
import sys
import threading
import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from monorail_exu.errors import CaseError
from monorail_exu.studies.study import Study, Task
from monorail_exu.studies.work import TaskError, run_task

log = logging.getLogger(__name__)


def _init_worker(parent_pid: int | None = None) -> None:
    """Set up a pool worker: ignore Ctrl-C (the main process stops the pool), end on SIGTERM
    (the main process's own handler, inherited through fork, is not the worker's), and end
    when the main process dies (killed: no orphaned workers)."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    if parent_pid is None:
        return
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(1, signal.SIGTERM, 0, 0, 0)  # PR_SET_PDEATHSIG
        except Exception:  # pragma: no cover - no prctl: the watchdog below does it
            pass
    if os.getppid() != parent_pid:  # the parent died before prctl took effect
        os._exit(1)
    import threading

    def watchdog():
        while True:
            time.sleep(2.0)
            if os.getppid() != parent_pid:
                os._exit(1)

    threading.Thread(target=watchdog, name="parent-watchdog", daemon=True).start()


#: ``on_result(task, metrics, error, traceback_text)``: called once per finished task.
OnResult = Callable[[Task, "dict | None", "str | None", str], None]


def run_in_process(study: Study, tasks: list[Task], on_result: OnResult, function: Callable = run_task) -> None:
    """Run tasks one after the other in this process.

    ``function`` is the worker function (default :func:`~monorail_exu.studies.work.run_task`);
    any job with ``task_args(task)`` and tasks with a ``key`` runs the same way (the fleet
    monitor's recordings do).
    """
    for task in tasks:
        try:
            metrics = function(*study.task_args(task))
        except TaskError as exc:
            on_result(task, None, exc.message, exc.traceback_text)
        else:
            on_result(task, metrics, None, "")


def _mp_context():
    """fork on Linux (no main-module guard needed in user scripts, instant start;
    the pool is started before any progress-bar thread), else the platform default."""
    if sys.platform.startswith("linux") and "fork" in multiprocessing.get_all_start_methods():
        return multiprocessing.get_context("fork")
    return multiprocessing.get_context()


def _stop_pool(executor, futures) -> None:
    """Cancel what has not started, and end the worker processes (their running tasks
    are lost and computed on the next run)."""
    for fut in futures:
        fut.cancel()
    processes = list((getattr(executor, "_processes", None) or {}).values())  # before shutdown clears it
    terminate = getattr(executor, "terminate_workers", None)  # Python >= 3.14
    if terminate is not None:
        try:
            terminate()
        except Exception:  # pragma: no cover
            pass
    for proc in processes:
        try:
            proc.terminate()
        except Exception:  # pragma: no cover - already gone
            pass
    executor.shutdown(wait=False, cancel_futures=True)


def _error_of(exc: BaseException) -> tuple[str, str]:
    if isinstance(exc, TaskError):
        return exc.message, exc.traceback_text
    return f"{type(exc).__name__}: {exc}", "".join(traceback.format_exception(exc))


def _pool_round(study: Study, tasks: list[Task], on_result: OnResult, workers: int,
                on_started: Callable[[], None], function: Callable = run_task) -> tuple[set[str], bool]:
    """Run tasks in one process pool; return the keys finished and whether the pool
    broke (a worker process died: crash, out of memory, killed)."""
    from concurrent.futures import ProcessPoolExecutor, as_completed
    from concurrent.futures.process import BrokenProcessPool

    executor = ProcessPoolExecutor(max_workers=workers, mp_context=_mp_context(), initializer=_init_worker,
                                   initargs=(os.getpid(),))
    futures: dict = {}
    finished: set[str] = set()
    broken = False
    try:
        for task in tasks:
            futures[executor.submit(function, *study.task_args(task))] = task
        on_started()
        for fut in as_completed(futures):
            task = futures[fut]
            exc = fut.exception()
            if isinstance(exc, BrokenProcessPool):
                broken = True
                continue
            if exc is None:
                on_result(task, fut.result(), None, "")
            else:
                on_result(task, None, *_error_of(exc))
            finished.add(task.key)
    except BaseException:
        _stop_pool(executor, futures)
        raise
    executor.shutdown(wait=True)
    return finished, broken


def run_pool(study: Study, tasks: list[Task], on_result: OnResult, workers: int,
              on_started: Callable[[], None] = lambda: None, function: Callable = run_task) -> None:
    """Run tasks on local worker processes (``function`` as in :func:`run_in_process`).

    If a worker process dies, the tasks not finished are run again in a new pool;
    when a round makes no progress, the first remaining task is run alone, and
    recorded as failed if its process dies again.
    """
    remaining = list(tasks)
    started = False

    def started_once():
        nonlocal started
        if not started:
            started = True
            on_started()

    while remaining:
        finished, broken = _pool_round(study, remaining, on_result, min(workers, len(remaining)), started_once,
                                       function)
        remaining = [t for t in remaining if t.key not in finished]
        if not broken or not remaining:
            continue
        log.warning("a worker process died; %d tasks to run again", len(remaining))
        if finished:
            continue
        suspect = remaining[0]
        alone, broken = _pool_round(study, [suspect], on_result, 1, started_once, function)
        if broken and not alone:
            on_result(suspect, None, "WorkerDied: the worker process running this task died "
                      "(crash in the solver, or out of memory)", "")
        remaining = remaining[1:]


#: Seconds to wait for a Dask scheduler to answer before giving up.
CONNECT_TIMEOUT_S = 5.0

_ADDRESS_RE = re.compile(r"^(?:(?:tcp|tls|ws|wss|ucx)://)?(?:\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9_.\-]+):(?P<port>\d{1,5})$")


def check_scheduler_address(address: str) -> None:
    """Refuse a Dask scheduler address that is not ``[protocol://]host:port``.

    Raises
    ------
    CaseError
        ``--scheduler ADDRESS: not a scheduler address (...)``.
    """
    m = _ADDRESS_RE.match(address) if isinstance(address, str) else None
    if m is None or not 0 < int(m.group("port")) < 65536:
        raise CaseError(f"--scheduler {address}: not a scheduler address "
                        f"(expected [tcp://]host:port, e.g. tcp://scheduler:8786)")


@dataclass
class DaskConnection:
    """A Dask distributed client for a study, and whether the study opened it."""

    distributed: Any
    client: Any
    own: bool

    def close(self) -> None:
        """Close the client if the study opened it."""
        if self.own:
            self.client.close()


def _probe_scheduler(address: str, timeout_s: float) -> None:
    """Open one connection to ``address`` and read the Dask handshake, within ``timeout_s``.

    distributed's own client waits for the handshake without a limit: a server that
    accepts the connection and never answers would hold the study forever.

    Raises
    ------
    TimeoutError
        Nothing answered within ``timeout_s``.
    OSError
        The connection was refused or broken.
    """
    import asyncio

    from distributed.comm import connect

    async def probe():
        comm = await asyncio.wait_for(connect(address, timeout=timeout_s), timeout_s)
        await comm.close()

    outcome: dict = {}

    def run():
        try:
            asyncio.run(probe())
        except BaseException as exc:  # handed to the caller's thread
            outcome["error"] = exc

    thread = threading.Thread(target=run, name="dask-probe", daemon=True)
    thread.start()
    thread.join(timeout_s + 5.0)
    if thread.is_alive():  # pragma: no cover - asyncio's own timeout comes first
        raise TimeoutError(f"no answer in {timeout_s:g} s")
    error = outcome.get("error")
    if isinstance(error, TimeoutError):
        raise TimeoutError(f"no answer in {timeout_s:g} s") from None
    if error is not None:
        raise error


def connect_dask(scheduler: Any, timeout_s: float = CONNECT_TIMEOUT_S) -> DaskConnection:
    """Connect to a Dask scheduler (an address) or take a client as it is.

    Parameters
    ----------
    scheduler : str or distributed.Client
        ``[tcp://]host:port`` of a running scheduler, or a client.
    timeout_s : float
        Seconds to wait for the scheduler, s: for the connection and for each of its
        answers (a server that accepts the connection but never answers is given up
        after this long).

    Raises
    ------
    CaseError
        Dask distributed is not installed, the address is malformed, or no
        scheduler answered within ``timeout_s``.
    """
    try:
        import distributed
    except ImportError as exc:
        raise CaseError(f"--scheduler {scheduler}: running on a Dask cluster needs Dask distributed, "
                        f"which is not installed (pip install 'monorail-exu[dask]')") from exc
    if hasattr(scheduler, "submit"):
        return DaskConnection(distributed, scheduler, False)
    check_scheduler_address(scheduler)
    # made in two steps so that a client that failed to connect can be closed at once (left to the
    # garbage collector, it blocks the exit of the program for its own close timeout)
    client = None
    try:
        if "://" not in scheduler or scheduler.startswith("tcp://"):
            _probe_scheduler(scheduler, timeout_s)
        client = distributed.Client.__new__(distributed.Client)
        client.__init__(scheduler, set_as_default=False, timeout=timeout_s)
    except Exception as exc:  # refused, timed out, or an answer that is not a Dask scheduler's
        if client is not None:
            try:
                client.close(timeout=1)
            except Exception:  # pragma: no cover - nothing was opened
                pass
        reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        if isinstance(exc, (OSError, TimeoutError)):
            raise CaseError(f"--scheduler {scheduler}: no Dask scheduler answered within {timeout_s:g} s "
                            f"({reason})") from None
        raise CaseError(f"--scheduler {scheduler}: not a Dask scheduler ({type(exc).__name__}: {reason})") from None
    return DaskConnection(distributed, client, True)


#: Seconds a study on Dask goes on with no worker in the cluster, or no answer from its
#: scheduler, before the tasks not finished are reported as failed.
NO_WORKER_TIMEOUT_S = 60.0
#: Seconds between two looks at the cluster while the tasks run.
POLL_S = 1.0


def _cluster_problem(client) -> str | None:
    """Why no task can run on the cluster now (no worker, a silent scheduler), or None."""
    try:
        info = client.sync(client.scheduler.identity, n_workers=0, callback_timeout=5 * POLL_S)
    except Exception as exc:  # timed out, connection lost
        return f"the Dask scheduler did not answer ({type(exc).__name__})"
    return None if info.get("n_workers", 0) > 0 else "no Dask worker in the cluster"


def run_dask(study: Study, tasks: list[Task], on_result: OnResult, dask: DaskConnection,
             no_worker_timeout_s: float | None = None, function: Callable = run_task) -> None:
    """Run tasks on a Dask cluster (the connection stays open; ``function`` as in
    :func:`run_in_process`, sent by reference).

    A worker that dies while it runs a task is covered by the scheduler's own retry:
    the task runs again on another worker (or on the worker its nanny restarts), and
    after ``distributed.scheduler.allowed-failures`` deaths it fails (``KilledWorker``,
    reported as the task's error). If the cluster has no worker, or its scheduler
    does not answer, for ``no_worker_timeout_s`` s (default :data:`NO_WORKER_TIMEOUT_S`),
    the tasks not finished are cancelled and reported as failed (the next run
    computes them).
    """
    client, distributed = dask.client, dask.distributed
    patience = NO_WORKER_TIMEOUT_S if no_worker_timeout_s is None else no_worker_timeout_s
    futures: dict = {}
    try:
        for task in tasks:
            futures[client.submit(function, *study.task_args(task), pure=False, retries=0)] = task
        pending = set(futures)
        stalled_since = None
        while pending:
            try:
                with client.as_current():   # wait() asks for the current client
                    done, not_done = distributed.wait(list(pending), timeout=POLL_S, return_when="FIRST_COMPLETED")
            except TimeoutError:
                done, not_done = set(), pending
            for fut in done:
                _report_dask(fut, futures[fut], on_result)
            pending = set(not_done)
            problem = _cluster_problem(client) if pending else None
            if problem is None:
                stalled_since = None
                continue
            stalled_since = stalled_since if stalled_since is not None else time.monotonic()
            if time.monotonic() - stalled_since >= patience:
                log.warning("%s for %g s: %d tasks not run", problem, patience, len(pending))
                client.cancel(list(pending))
                for fut in pending:
                    on_result(futures[fut], None, f"NoDaskWorker: {problem} for {patience:g} s; the task was "
                              f"not run (rerun the study to compute it)", "")
                return
    except BaseException:
        try:
            client.cancel(list(futures))
        except Exception:  # pragma: no cover
            pass
        raise


def _report_dask(fut, task: Task, on_result: OnResult) -> None:
    """Hand a finished Dask future's metrics or error to ``on_result``; release it."""
    try:
        metrics = fut.result()
    except (KeyboardInterrupt, SystemExit):
        raise
    except BaseException as exc:  # the worker's exception, a KilledWorker, a cancellation
        on_result(task, None, *_error_of(exc))
    else:
        on_result(task, metrics, None, "")
    fut.release()


def cpu_count() -> int:
    """Cores this process may use."""
    try:
        return len(os.sched_getaffinity(0)) or 1
    except AttributeError:  # pragma: no cover - not on Linux
        return os.cpu_count() or 1

