"""numba, with its on-disk cache in a folder the user can write.

numba caches compiled functions next to their source (``__pycache__``). Where the
installed package folder is read-only, the cache goes to a user cache folder,
``$XDG_CACHE_HOME/monorail-exu/numba`` (default ``~/.cache/monorail-exu/numba``), unless
``NUMBA_CACHE_DIR`` is set already. Import numba from here, not directly, so that this
is settled before anything compiles.

A process compiles (or loads from the cache) each kernel at its first call, once: a
study's workers, which run many tasks each, pay it once per worker. Measured on a
2-core machine: about 3-4 s with an empty cache, 0.2-0.3 s from the cache.
"""
from __future__ import annotations

import os
import sys
import tempfile
from pathlib import Path

PACKAGE_FOLDER = Path(__file__).resolve().parent


def user_cache_folder() -> Path:
    """The toolkit's numba cache folder under the user's cache home."""
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "monorail-exu" / "numba"


def folder_writable(folder: Path) -> bool:
    """Whether a file can be created in ``folder`` (or in it once created): tried, not guessed
    from permission bits (which a read-only file system or a root user make misleading)."""
    target = folder / "__pycache__"
    try:
        target.mkdir(exist_ok=True)
        with tempfile.TemporaryFile(dir=target):
            return True
    except OSError:
        return False


def choose_cache_folder(package_folder: Path = PACKAGE_FOLDER) -> str | None:
    """Set ``NUMBA_CACHE_DIR`` to the user cache folder when it is unset and the package
    folder is read-only; returns the folder set, or None if numba's default stays."""
    if os.environ.get("NUMBA_CACHE_DIR") or folder_writable(package_folder):
        return None
    folder = str(user_cache_folder())
    os.environ["NUMBA_CACHE_DIR"] = folder
    if "numba" in sys.modules:   # numba read its settings at import: make it read them again
        sys.modules["numba"].core.config.reload_config()
    return folder


choose_cache_folder()

import numba  # noqa: E402  (after the cache folder is settled)

njit = numba.njit
