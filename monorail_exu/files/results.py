"""Results folders: created whole or not at all.

Everything a command writes goes into a hidden temporary folder beside the target;
only when all files are complete is it moved into place. An interrupted or failed
run therefore never leaves half-written results. :func:`check_target` refuses a
target that could not be written before any work is done.

Files inside the folder are written with :mod:`monorail_exu.files.plain`
(:func:`write_json`, :func:`write_yaml`) and :mod:`monorail_exu.files.tables`.
"""
from __future__ import annotations

import os
import shutil
import tempfile
from contextlib import contextmanager
from pathlib import Path

from monorail_exu.errors import CaseError, OutputError
from monorail_exu.files.atomic import folder_mode

__all__ = ["check_file_target", "check_target", "staged_folder"]


def check_target(out: str | os.PathLike, force: bool) -> None:
    """Refuse a results folder that cannot be written, before any work is done.

    Raises
    ------
    CaseError
        ``out`` is a non-empty folder and ``force`` is not set.
    OutputError
        ``out`` is not a folder, lies under a file, or its nearest existing
        ancestor folder is not writable.
    """
    out = Path(out)
    if out.exists():
        if not out.is_dir():
            raise OutputError(f"{out}: exists and is not a folder")
        if any(out.iterdir()) and not force:
            raise CaseError(f"{out}: folder is not empty (use --force to replace it)")
    _check_creatable(out, "folder")


def check_file_target(path: str | os.PathLike, force: bool) -> None:
    """Refuse a file that could not be written, before any work is done.

    Raises
    ------
    CaseError
        ``path`` exists and ``force`` is not set.
    OutputError
        ``path`` is a folder, lies under a file, or its nearest existing ancestor
        folder is not writable.
    """
    path = Path(path)
    if path.is_dir():
        raise OutputError(f"{path}: is a folder, not a file")
    if path.exists() and not force:
        raise CaseError(f"{path}: exists (use --force to replace it)")
    _check_creatable(path, "file")


def _check_creatable(path: Path, kind: str) -> None:
    """``path`` can be created: its nearest existing ancestor is a writable folder."""
    parent = path.absolute().parent
    while not parent.exists():
        parent = parent.parent
    if not parent.is_dir():
        raise OutputError(f"{path}: cannot create the {kind}: {parent} is a file, not a folder")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise OutputError(f"{path}: cannot write into {parent} (permission denied)")


@contextmanager
def staged_folder(out: str | os.PathLike, force: bool = False):
    """Yield a temporary folder that replaces ``out`` when the block succeeds.

    The folder gets the user's umask (``0o777 & ~umask``); a failure inside the
    block removes it and leaves ``out`` as it was.

    Raises
    ------
    OutputError
        The temporary folder cannot be created beside ``out``.
    """
    out = Path(out)
    check_target(out, force)
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.partial-", dir=out.parent))
    except OSError as exc:
        raise OutputError(f"{out}: cannot create the folder ({exc.strerror or exc})") from None
    os.chmod(tmp, folder_mode())   # mkdtemp makes it private; a results folder is not
    try:
        yield tmp
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    if out.exists():
        shutil.rmtree(out)
    os.replace(tmp, out)
