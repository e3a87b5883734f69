"""Reading an input file with a limit: regular files only, at most so many bytes and lines.

Every file the toolkit reads as input (case, vehicle, study, import map, manifest, run
files, track profiles) goes through :func:`read_limited`, so that no input can make a
reader wait forever (a named pipe, a terminal) or read until memory runs out
(``/dev/zero``, a file far larger than any real one). The limits of each kind are
where its reader is (``config/schema.py`` for YAML, ``files/measurement_format.py``
for run files, ``inputs/profile_csv.py`` for track profiles) and in the manual (What a run writes).
"""
from __future__ import annotations

import os
import stat
from pathlib import Path

__all__ = ["file_kind", "inside_folder", "read_limited", "refuse_irregular", "stat_input"]

def file_kind(mode: int) -> str:
    """What a file that is not a regular file is, in words (``a named pipe (FIFO)``)."""
    for test, name in ((stat.S_ISDIR, "a folder"), (stat.S_ISCHR, "a character device"),
                       (stat.S_ISBLK, "a block device"), (stat.S_ISFIFO, "a named pipe (FIFO)"),
                       (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return name
    return "not a regular file"


def _size_text(n: int) -> str:
    """A byte count for a message: ``1 MiB``, ``2.5 GiB``, ``812 bytes``."""
    for unit, size in (("GiB", 1 << 30), ("MiB", 1 << 20), ("KiB", 1 << 10)):
        if n >= size:
            return f"{n / size:.4g} {unit}"
    return f"{n} bytes"


def refuse_irregular(path: str | os.PathLike, label: str, error: type[Exception], what: str = "file") -> os.stat_result:
    """The file's status if it is a regular file (symbolic links followed); else one line.

    Parameters
    ----------
    path : str or path-like
    label : str
        The file's name as the message shows it.
    error : exception class
        Raised with one line: ``label: cannot read (file not found)``, ``label: cannot
        read (<reason>)`` or ``label: is a named pipe (FIFO), not a regular file; a
        <what> must be a regular file``.
    what : str
        What the file is, for the message (``track profile``).
    """
    status = stat_input(path, label, error)
    if not stat.S_ISREG(status.st_mode):
        raise _irregular(label, status.st_mode, what, error)
    return status


def stat_input(path: str | os.PathLike, label: str, error: type[Exception], *,
               missing: str = "cannot read (file not found)", unreadable: str = "cannot read") -> os.stat_result:
    """``os.stat(path)`` (symbolic links followed); a path that cannot be looked at is one line.

    ``path``, ``label`` and ``error`` are as for :func:`refuse_irregular`; ``error`` is
    raised with ``label: <missing>`` for a path that does not exist, else with
    ``label: <unreadable> (<reason>)``, the reason as the system gives it (``Permission
    denied``). ``missing`` and ``unreadable`` are the words of the two messages (the
    defaults are those of every input file; a logger's source has its own).
    """
    try:
        return os.stat(path)
    except FileNotFoundError:
        raise error(f"{label}: {missing}") from None
    except OSError as exc:
        raise error(f"{label}: {unreadable} ({exc.strerror or exc})") from None


def _irregular(label: str, mode: int, what: str, error: type[Exception]) -> Exception:
    return error(f"{label}: is {file_kind(mode)}, not a regular file; a {what} must be a regular file")


def read_limited(path: str | os.PathLike, label: str, error: type[Exception], *, max_bytes: int,
                 max_lines: int | None = None, what: str = "file") -> bytes:
    """The bytes of a regular file of at most ``max_bytes`` bytes and ``max_lines`` lines.

    Devices, named pipes, sockets and folders are refused before they are opened for
    reading (a pipe is opened without waiting for a writer); the size is checked
    before reading and again while reading (a file that grows is read at most one byte
    beyond the limit).

    Parameters
    ----------
    path, label, error, what
        As for :func:`refuse_irregular`; ``error`` is also raised (one line naming
        ``label`` and the limit) for a file beyond a limit.
    max_bytes : int
        Largest accepted size, bytes.
    max_lines : int, optional
        Largest accepted number of lines (newline characters; a last line without one is
        not counted), checked once the bytes are read (they are within ``max_bytes``);
        None: no line limit.

    Returns
    -------
    bytes
    """
    status = refuse_irregular(path, label, error, what)
    if status.st_size > max_bytes:
        raise _too_large(label, status.st_size, max_bytes, what, error)

    def read(fh, size):
        data = fh.read(min(size, max_bytes) + 1)
        if size < len(data) <= max_bytes:   # the file grows while it is read
            data += fh.read(max_bytes + 1 - len(data))
        return data

    data = _read_regular(path, label, error, what, read)
    if len(data) > max_bytes:
        raise _too_large(label, len(data), max_bytes, what, error, grew=True)
    if max_lines is not None and data.count(b"\n") > max_lines:
        raise error(f"{label}: more than {max_lines:,} lines, the most a {what} may have")
    return data


def read_head(path: str | os.PathLike, label: str, error: type[Exception], *, max_bytes: int,
              what: str = "file") -> bytes:
    """The first ``max_bytes`` bytes (or fewer) of a regular file, whatever its size.

    Devices, named pipes, sockets and folders are refused as by :func:`read_limited`.
    """
    refuse_irregular(path, label, error, what)
    return _read_regular(path, label, error, what, lambda fh, size: fh.read(max_bytes))


def _read_regular(path, label: str, error: type[Exception], what: str, read) -> bytes:
    """``read(fh, size)`` of a file opened without waiting (a pipe never blocks the open) and
    checked again to be a regular file once open (``size`` its size then); a read error is
    one line naming ``label``."""
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except OSError as exc:
        raise error(f"{label}: cannot read ({exc.strerror or exc})") from None
    with os.fdopen(fd, "rb") as fh:
        current = os.fstat(fd)
        if not stat.S_ISREG(current.st_mode):   # replaced between the two looks
            raise _irregular(label, current.st_mode, what, error)
        try:
            return read(fh, current.st_size)
        except OSError as exc:
            raise error(f"{label}: cannot read ({exc.strerror or exc})") from None


def _too_large(label: str, size: int, limit: int, what: str, error: type[Exception], grew: bool = False):
    got = f"more than {_size_text(limit)}" if grew else _size_text(size)
    return error(f"{label}: {got}, larger than the {_size_text(limit)} a {what} may have")


def inside_folder(path: Path, folder: Path) -> bool:
    """True if ``path``, every symbolic link followed, lies inside ``folder`` (also resolved)."""
    real, root = Path(os.path.realpath(path)), Path(os.path.realpath(folder))
    return real == root or root in real.parents
