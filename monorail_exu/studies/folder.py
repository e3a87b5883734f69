"""The results folder of a study, and the files the study writes in it.

``<out>/`` holds ``study.resolved.yaml`` (the study as run), ``tasks/`` (the task
cache, :class:`monorail_exu.studies.tasks.TaskStore`), ``study.partial.csv`` while
tasks are missing (rewritten as they finish), ``study.csv`` once every task has
been computed (the partial table is then moved there), and ``plots/``
(:func:`monorail_exu.studies.plots.write_study_plots`). Every file is written
through :func:`~monorail_exu.files.atomic.atomic_write_text` (the user's umask).
"""
from __future__ import annotations

import logging
from pathlib import Path
from typing import TYPE_CHECKING

import yaml

from monorail_exu import __version__
from monorail_exu.errors import CaseError
from monorail_exu.files.atomic import atomic_write_text
from monorail_exu.files.plain import plain, write_yaml

if TYPE_CHECKING:
    from monorail_exu.studies.study import Study, Task

log = logging.getLogger(__name__)

#: The table of a study whose every task has been computed.
TABLE = "study.csv"
#: The table while tasks are missing (a study running, interrupted or stopped).
PARTIAL_TABLE = "study.partial.csv"
#: The study as run.
RESOLVED = "study.resolved.yaml"


def default_study_out(study: Study) -> Path:
    """``results/<study name>/``."""
    return Path("results") / study.name


def check_study_folder(out: Path, study: Study) -> None:
    """An existing results folder is reused, unless it belongs to another study."""
    if out.exists() and not out.is_dir():
        raise CaseError(f"{out}: exists and is not a folder")
    marker = out / "study.resolved.yaml"
    if marker.is_file():
        try:
            other = (yaml.safe_load(marker.read_text(encoding="utf-8")) or {}).get("name")
        except (yaml.YAMLError, OSError, AttributeError):
            other = None
        if other is not None and other != study.name:
            raise CaseError(f"{out}: holds the results of study '{other}', not '{study.name}' "
                            f"(choose another --out)")


def resolved_document(study: Study, tasks: list[Task]) -> dict:
    """Content of ``study.resolved.yaml``: the study as run, its variants, the resolved base case."""
    doc = dict(study.spec)
    doc["package_version"] = __version__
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


def write_table(out: Path, text: str) -> Path:
    """Write the complete table, ``study.csv``, and remove ``study.partial.csv``."""
    path = out / TABLE
    atomic_write_text(path, text)
    (out / PARTIAL_TABLE).unlink(missing_ok=True)
    return path


def withdraw_table(out: Path) -> None:
    """Remove a ``study.csv`` of an earlier run: it no longer describes the folder
    (the study changed, or tasks must be computed again); the tasks stay cached."""
    path = out / TABLE
    if path.is_file():
        log.info("%s: tasks are missing; the table is rewritten as %s until they are done", path, PARTIAL_TABLE)
        path.unlink()
