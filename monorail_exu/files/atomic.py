"""Atomic file writes: a file is either complete under its name or not there at all.

Every file the toolkit writes goes through :func:`atomic_write`: the content goes
to a hidden temporary file in the target's folder, is flushed to disk, and is then
moved over the target with :func:`os.replace`. The file gets the permissions any
ordinary file of the user gets (``0o666`` minus the umask, e.g. ``0o644`` under
umask ``022``), not the private ``0o600`` of a bare temporary file.

Typical use::

    atomic_write_text(path, text)                 # a whole text at once
    atomic_write(path, lambda fh: np.savetxt(fh, data, delimiter=","))   # streamed
"""
from __future__ import annotations

import io
import os
import tempfile
from collections.abc import Callable
from pathlib import Path

__all__ = ["atomic_write", "atomic_write_text", "file_mode", "folder_mode", "fsync_folder"]


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def file_mode() -> int:
    """Permission bits of a new file under the current umask (``0o666 & ~umask``)."""
    return 0o666 & ~_umask()


def folder_mode() -> int:
    """Permission bits of a new folder under the current umask (``0o777 & ~umask``)."""
    return 0o777 & ~_umask()


def atomic_write(path: str | os.PathLike, write: Callable[[io.TextIOBase], None]) -> Path:
    """Write a UTF-8 text file through a temporary file and :func:`os.replace`.

    Parameters
    ----------
    path : path-like
        Target file; its folder is created if missing.
    write : callable
        Called with the open text handle (newlines written as ``\\n``).

    Returns
    -------
    Path
        The file written.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        os.fchmod(fd, file_mode())
        with os.fdopen(fd, "w", encoding="utf-8", newline="\n") as fh:
            write(fh)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
    return path


def atomic_write_text(path: str | os.PathLike, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically; see :func:`atomic_write`."""
    return atomic_write(path, lambda fh: fh.write(text))


def fsync_folder(folder: str | os.PathLike) -> None:
    """Make renames inside ``folder`` durable (a no-op where folders cannot be opened)."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)
