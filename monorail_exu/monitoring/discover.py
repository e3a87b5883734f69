"""The recordings below a fleet folder, their identity and their content key.

Every folder with a ``manifest.yaml`` at any depth is one recording
(``docs/monitoring.md``). Its identity is the manifest's ``train``, ``car`` and
``recorded_at`` (ISO 8601 with its time zone); a data set of a train (``train_cars`` and
``car<k>_`` channels) needs no ``car``. The folder is walked lazily (:func:`walk`), so a
fleet of any size is never held in memory as data; only these small records are.

The content key of a recording is the sha256 of its files' names and bytes
(:func:`content_key`). A rerun need not read them again: :class:`Index` keeps, per
folder, the files' sizes and modification times with the key and identity found, and
a folder whose files did not change is taken from it unread.
"""
from __future__ import annotations

import datetime as _dt
import hashlib
import json
import logging
import os
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import yaml

from monorail_exu import __version__
from monorail_exu.errors import MeasurementError
from monorail_exu.files.atomic import atomic_write_text
from monorail_exu.files.measurement import MANIFEST_NAME

log = logging.getLogger(__name__)

#: Version of what a recording's cached result holds; part of every content key.
RESULT_VERSION = "monorail-monitor-recording/1"


@dataclass
class Recording:
    """One recording folder found below the fleet folder.

    Attributes
    ----------
    path : str
        Its folder relative to the fleet folder, with ``/`` (the name in ``monitor.json``).
    folder : Path
        Its folder.
    key : str or None
        Content key (64 hex digits); None where the folder could not be read.
    train : str or None
    car : int or None
        The manifest's ``car``; None for a data set of a train (``car<k>_`` channels).
    recorded_at : str or None
        As written in the manifest.
    problem : str or None
        Why it is skipped before any analysis (a manifest key missing, unreadable).
    """

    path: str
    folder: Path
    key: str | None = None
    train: str | None = None
    car: int | None = None
    recorded_at: str | None = None
    problem: str | None = None

    @property
    def time(self) -> _dt.datetime:
        """``recorded_at`` as an aware datetime (UTC for comparisons)."""
        return parse_time(self.recorded_at)


def parse_time(text: str) -> _dt.datetime:
    """An ISO 8601 time with its time zone, e.g. ``2027-03-14T08:15:00+08:00``.

    Raises
    ------
    ValueError
        Not ISO 8601, or without a time zone.
    """
    t = _dt.datetime.fromisoformat(str(text).strip().replace("Z", "+00:00"))
    if t.tzinfo is None or t.utcoffset() is None:
        raise ValueError("has no time zone (write it as 2027-03-14T08:15:00+08:00)")
    return t


def walk(fleet: Path, exclude: Path | None = None) -> Iterator[Path]:
    """Every folder below ``fleet`` holding a manifest, in sorted order, lazily.

    ``exclude`` (the output folder, where it lies inside the fleet) is not entered;
    symbolic links to folders are not followed.
    """
    skip = exclude.resolve() if exclude is not None and exclude.exists() else None
    for root, dirs, files in os.walk(fleet, followlinks=False):
        here = Path(root)
        if skip is not None and here.resolve() == skip:
            dirs[:] = []
            continue
        dirs.sort()
        if MANIFEST_NAME in files:
            yield here


def _signature(folder: Path) -> list:
    """Names, sizes and modification times (ns) of a folder's regular files."""
    out = []
    with os.scandir(folder) as it:
        for entry in it:
            if entry.is_file(follow_symlinks=False):
                st = entry.stat(follow_symlinks=False)
                out.append([entry.name, st.st_size, st.st_mtime_ns])
    return sorted(out)


def content_key(folder: Path, names: list[str]) -> str:
    """sha256 of the files' names and bytes (read in 1 MiB blocks) and :data:`RESULT_VERSION`."""
    h = hashlib.sha256(f"{RESULT_VERSION} {__version__}\n".encode())
    for name in names:
        h.update(name.encode("utf-8") + b"\0")
        with open(folder / name, "rb") as f:
            for block in iter(lambda: f.read(1 << 20), b""):
                h.update(block)
        h.update(b"\0")
    return h.hexdigest()


def identity(folder: Path) -> tuple[str | None, int | None, str | None, str | None]:
    """``(train, car, recorded_at, problem)`` from a manifest (scalars read as text).

    ``problem`` is the one-line reason the recording is skipped (None when it is not).
    """
    from monorail_exu.config.schema import read_yaml_text

    try:
        text = read_yaml_text(folder / MANIFEST_NAME, MANIFEST_NAME, MeasurementError)
        raw = yaml.load(text, Loader=yaml.BaseLoader)     # every scalar as written
    except MeasurementError as exc:
        return None, None, None, str(exc)
    except yaml.YAMLError as exc:
        return None, None, None, f"{MANIFEST_NAME}: not valid YAML ({str(exc).splitlines()[0]})"
    if not isinstance(raw, dict):
        return None, None, None, f"{MANIFEST_NAME}: expected a mapping of keys"
    train, car, at = raw.get("train"), raw.get("car"), raw.get("recorded_at")
    if not isinstance(train, str) or not train.strip():
        return None, None, None, f"{MANIFEST_NAME}: train: missing (the train's fleet number)"
    train = train.strip()
    if at is None or not isinstance(at, str):
        return train, None, None, f"{MANIFEST_NAME}: recorded_at: missing (ISO 8601 with its time zone)"
    try:
        parse_time(at)
    except ValueError as exc:
        why = str(exc) if "time zone" in str(exc) else "not an ISO 8601 time"
        return train, None, at, f"{MANIFEST_NAME}: recorded_at: {at!r} {why}"
    if car is None:
        if raw.get("train_cars") is None:
            return train, None, at, (f"{MANIFEST_NAME}: car: missing (the instrumented car; a data set of a "
                                     f"train gives train_cars and car<k>_ channels instead)")
        return train, None, at, None
    try:
        k = int(str(car))
    except ValueError:
        return train, None, at, f"{MANIFEST_NAME}: car: expected a car number >= 1 (got {car!r})"
    if k < 1:
        return train, None, at, f"{MANIFEST_NAME}: car: expected a car number >= 1 (got {car!r})"
    return train, k, at, None


class Index:
    """What the last run found per recording folder (``<out>/recordings/index.json``).

    Per relative path: the folder's file signature, its content key and identity.
    """

    def __init__(self, path: Path):
        self.path = path
        self.entries: dict = {}
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
            if isinstance(data, dict) and data.get("version") == RESULT_VERSION:
                self.entries = data.get("folders", {})
        except (OSError, ValueError):
            pass

    def recording(self, fleet: Path, folder: Path) -> Recording:
        """The recording of a folder: from the index where its files did not change, else read."""
        rel = folder.relative_to(fleet).as_posix() or "."
        try:
            sig = _signature(folder)
        except OSError as exc:
            return Recording(rel, folder, problem=f"{rel}: cannot be read ({exc.strerror or exc})")
        old = self.entries.get(rel)
        if old is not None and old.get("signature") == sig:
            return Recording(rel, folder, old.get("key"), old.get("train"), old.get("car"), old.get("recorded_at"),
                             old.get("problem"))
        train, car, at, problem = identity(folder)
        key = None
        if problem is None:
            try:
                key = content_key(folder, [s[0] for s in sig])
            except OSError as exc:
                problem = f"cannot be read ({exc.strerror or exc})"
        rec = Recording(rel, folder, key, train, car, at, problem)
        self.entries[rel] = {"signature": sig, "key": key, "train": train, "car": car, "recorded_at": at,
                             "problem": problem}
        return rec

    def save(self, present: set[str]) -> None:
        """Write the index (atomically), keeping only the folders still present."""
        folders = {k: v for k, v in self.entries.items() if k in present}
        atomic_write_text(self.path, json.dumps({"version": RESULT_VERSION, "folders": folders}, indent=0,
                                                sort_keys=True) + "\n")
