"""The results folder of a study, and the files the study writes in it.

``<out>/`` holds ``study.resolved.yaml`` (the study as run), ``tasks/`` (the task
cache, :class:`monorail_exu.studies.tasks.TaskStore`), ``study.partial.csv`` while
tasks are missing (rewritten as they finish), ``study.csv`` once every task has
been computed (the partial table is then moved there), ``timings.csv`` beside it (the
tasks' wall times, kept out of ``study.csv`` so that it is the same byte for byte on
every rerun), ``plots/`` (:func:`monorail_exu.studies.plots.write_study_plots`) and
``.lock``, which the running study holds (:func:`lock_study_folder`: one study per
folder at a time). Every file is written through
:func:`~monorail_exu.files.atomic.atomic_write_text` (the user's umask).
"""
from __future__ import annotations

import logging
import os
from pathlib import Path
from typing import TYPE_CHECKING

import yaml

from monorail_exu import __version__
from monorail_exu.errors import CaseError, UsageError
from monorail_exu.files.atomic import atomic_write_text, output_error
from monorail_exu.files.bounded import read_head
from monorail_exu.files.inputs import case_inputs
from monorail_exu.files.locks import FileLock, holder, try_lock
from monorail_exu.files.plain import plain, write_yaml
from monorail_exu.files.provenance import provenance
from monorail_exu.files.results import refuse_unsafe_out

if TYPE_CHECKING:
    from monorail_exu.studies.study import Study, Task

log = logging.getLogger(__name__)

#: The table of a study whose every task has been computed.
TABLE = "study.csv"
#: The table while tasks are missing (a study running, interrupted or stopped).
PARTIAL_TABLE = "study.partial.csv"
#: The study as run.
RESOLVED = "study.resolved.yaml"
#: The tasks' wall times, beside the table.
TIMINGS = "timings.csv"
#: The lock a running study holds.
LOCK = ".lock"
#: Everything a study writes into its folder.
STUDY_ENTRIES = frozenset({TABLE, PARTIAL_TABLE, RESOLVED, TIMINGS, LOCK, "tasks", "plots"})


def default_study_out(study: Study) -> Path:
    """``results/<study name>/``."""
    return Path("results") / study.name


#: The bytes of a results folder's ``study.resolved.yaml`` read for its study's name (the
#: document starts with ``format`` and ``name``, :func:`resolved_document`).
MARKER_HEAD_BYTES = 4096


def study_name_of(marker: Path) -> str | None:
    """The ``name`` of the study a results folder's ``study.resolved.yaml`` belongs to, read
    from its first :data:`MARKER_HEAD_BYTES` bytes (whatever the file's size or content);
    None where it names none there."""
    try:
        head = read_head(marker, str(marker), CaseError, max_bytes=MARKER_HEAD_BYTES, what="study marker")
    except CaseError:
        return None
    for line in head.decode("utf-8", "replace").splitlines():
        if line.startswith("name:"):
            try:
                value = yaml.safe_load(line[len("name:"):])
            except yaml.YAMLError:
                return None
            return value if isinstance(value, str) else None
    return None


def check_study_folder(out: Path, study: Study) -> None:
    """An existing results folder is reused, unless it belongs to another study.

    Refused, before anything is written: the working folder or a parent of it, a
    symbolic link, a folder that holds one of the study's files (the study file, the
    case files, a vehicle file or a measured profile they read), a folder of another
    study, and a non-empty folder that holds anything a study does not write.
    """
    if out.exists() and not out.is_dir():
        raise CaseError(f"{out}: exists and is not a folder")
    refuse_unsafe_out(out, study_inputs(study))
    marker = out / RESOLVED
    if out.is_dir() and not marker.is_file():
        foreign = sorted(p.name for p in out.iterdir() if p.name not in STUDY_ENTRIES)
        if foreign:
            raise UsageError(f"--out {out}: holds files that are not a study's results ({', '.join(foreign[:3])}"
                             f"{', ...' if len(foreign) > 3 else ''}); choose another folder")
    if marker.is_file():
        other = study_name_of(marker)
        if other is not None and other != study.name:
            raise CaseError(f"{out}: holds the results of study '{other}', not '{study.name}' "
                            f"(choose another --out)")


def resolved_document(study: Study, tasks: list[Task]) -> dict:
    """Content of ``study.resolved.yaml``: the study as run, its variants, the resolved base case,
    and the dated provenance (:func:`~monorail_exu.files.provenance.provenance`)."""
    doc = dict(study.spec)
    doc["package_version"] = __version__
    doc["provenance"] = provenance()
    doc["base_case_file"] = study.base.source
    doc["tasks"] = len(tasks)
    doc["unique_tasks"] = len({t.key for t in tasks})
    doc["variants"] = [{"label": v["label"], "group": v["group"],
                        "changes": v["changes"], "parameters": v["parameters"]} for v in study.variants]
    doc["base_case"] = study.base.resolved()
    return plain(doc)


def write_resolved(out: Path, study: Study, tasks: list[Task]) -> Path:
    """Write ``study.resolved.yaml``; return its path."""
    path = out / RESOLVED
    write_yaml(path, resolved_document(study, tasks))
    return path


def write_partial_table(out: Path, text: str) -> Path:
    """Write the table of the tasks finished so far as ``study.partial.csv``."""
    path = out / PARTIAL_TABLE
    atomic_write_text(path, text)
    return path


def write_table(out: Path, text: str, timings: str) -> Path:
    """Write the complete table, ``study.csv``, and ``timings.csv``; remove ``study.partial.csv``."""
    path = out / TABLE
    atomic_write_text(out / TIMINGS, timings)
    atomic_write_text(path, text)
    (out / PARTIAL_TABLE).unlink(missing_ok=True)
    return path


def study_inputs(study: Study) -> list[tuple[str, Path]]:
    """The files a study reads: its own file, and every case's (:func:`case_inputs`)."""
    found = [("study file", Path(study.source))] if Path(study.source).is_file() else []
    for case in [study.base, *study.cases]:
        found += [item for item in case_inputs(case, "base case") if item not in found]
    return found


def lock_study_folder(out: Path) -> FileLock:
    """Take the study folder's lock (``.lock``, held until released or the process ends).

    Raises
    ------
    UsageError
        Another study is running into ``out``.
    OutputError
        ``out`` cannot be created or written.
    """
    try:
        out.mkdir(parents=True, exist_ok=True)
        lock = try_lock(out / LOCK, text=f"process {os.getpid()}\n")
    except OSError as exc:
        raise output_error(out, exc) from None
    if lock is None:
        raise UsageError(f"--out {out}: another study is running into this folder "
                         f"({holder(out / LOCK) or 'a running process'}); wait for it or choose another --out")
    return lock


def withdraw_table(out: Path) -> None:
    """Remove a ``study.csv`` of an earlier run: it no longer describes the folder
    (the study changed, or tasks must be computed again); the tasks stay cached."""
    path = out / TABLE
    if path.is_file():
        log.info("%s: tasks are missing; the table is rewritten as %s until they are done", path, PARTIAL_TABLE)
        path.unlink()
        (out / TIMINGS).unlink(missing_ok=True)
