"""Writer of measured data sets (format ``monorail-measurement/1``).

:func:`write_measurement` writes a data set that
:func:`~monorail_exu.files.measurement_reader.read_measurement` reads back to the
same :class:`~monorail_exu.response.Response` data; it refuses, before writing
anything, runs the reader would refuse.
"""
from __future__ import annotations

import math
import os
from pathlib import Path, PurePosixPath
from typing import Any

import numpy as np

from monorail_exu.errors import MeasurementError
from monorail_exu.files.atomic import atomic_write_text, fsync_folder
from monorail_exu.files.measurement_format import (
    MANIFEST_NAME,
    MAX_SPEED_MISMATCH,
    MEASUREMENT_FORMAT,
    SOURCE_RATE_KEY,
    SPEED_COLUMN,
    car_channel,
    channel_sort_key,
    check_speed_samples,
    check_time,
    format_number,
    has_carbody_z,
    is_number,
    log,
    speed_mismatch,
)
from monorail_exu.files.plain import yaml_text
from monorail_exu.files.tables import write_columns
from monorail_exu.response import Response, is_channel_name

__all__ = ["write_measurement"]


# Number formats of written files.  Data: 10 significant digits, i.e. a relative
# rounding error below 5e-10.  Time: 16 significant digits (relative error below
# 5e-16), which still prints accumulated grids such as 3 * 0.1 as 0.3.
_DATA_FMT = "%.10g"
_TIME_FMT = "%.16g"


def _run_file_names(runs: list[Response]) -> list[str]:
    """File name of every run: its name if it ends with .csv, else run_<speed>kmh.csv."""
    names: list[str | None] = []
    taken: set[str] = set()
    for k, r in enumerate(runs):
        name = r.name if isinstance(r.name, str) and r.name.lower().endswith(".csv") else None
        if name is not None:
            p = PurePosixPath(name.replace("\\", "/"))
            if p.is_absolute() or ".." in p.parts or name.startswith(("/", "\\")) or ":" in name:
                raise MeasurementError(
                    f"runs[{k}]: name {name!r}: must be a file name relative to the folder"
                )
            name = str(p)
            if name in taken:
                raise MeasurementError(f"runs[{k}]: name {name!r}: used by another run")
            taken.add(name)
        names.append(name)
    for k, r in enumerate(runs):
        if names[k] is None:
            base = f"run_{float(r.speed_kmh):g}kmh"
            name, n = f"{base}.csv", 2
            while name in taken:  # two unnamed runs at one speed
                name, n = f"{base}_{n}.csv", n + 1
            taken.add(name)
            names[k] = name
    return names  # type: ignore[return-value]


def _finite_column(values, t: np.ndarray, label: str, name: str) -> np.ndarray:
    """One column as float64, as long as the time and finite everywhere, or one line naming it."""
    x = np.asarray(values, dtype=np.float64)
    if x.shape != t.shape:
        raise MeasurementError(f"{label}: column {name!r}: {x.shape} samples, time has {t.shape}")
    bad = np.flatnonzero(~np.isfinite(x))
    if bad.size:
        what = "NaN" if np.isnan(x[bad[0]]) else "non-finite value"
        raise MeasurementError(f"{label}: column {name!r}, sample {int(bad[0])}: {what}")
    return x


def _check_speed_samples(r: Response, t: np.ndarray, label: str) -> np.ndarray | None:
    """Validate the per-sample speed of a run at varying speed (None for a constant speed)."""
    if r.speed_samples_kmh is None:
        return None
    v = _finite_column(r.speed_samples_kmh, t, label, SPEED_COLUMN)
    mean = check_speed_samples(v, label, lambda i: f"sample {i}")
    off = speed_mismatch(float(r.speed_kmh), mean)
    if off is not None:
        raise MeasurementError(
            f"{label}: speed_kmh {format_number(r.speed_kmh)} km/h differs from the mean of the per-sample "
            f"speed ({format_number(mean)} km/h) by {format_number(100.0 * off)} %, "
            f"at most {100.0 * MAX_SPEED_MISMATCH:g} % allowed"
        )
    return v


def _train_channel_key(name: str) -> tuple[int, int, int, int]:
    """Sort key of a channel of one car or of a train: car (0 without a prefix), body, place, axis."""
    car, channel = car_channel(name)
    return (car or 0, *channel_sort_key(channel))


def _check_response(r: Response, label: str, train_cars: int | None = None
                    ) -> tuple[np.ndarray, np.ndarray, list[str], np.ndarray | None]:
    """Validate a response for writing; return time, data matrix, channel order and the
    per-sample speed (None for a constant speed). ``train_cars``: the manifest's (a train's
    ``car<k>_`` channels need it and stay within it, the format's Trains section)."""
    start = r.metadata.get("start_position_m") if r.metadata else None
    if start is not None and (not is_number(start) or not math.isfinite(float(start))):
        raise MeasurementError(
            f"{label}: metadata start_position_m must be a finite number, got {start!r}"
        )
    rate = r.metadata.get(SOURCE_RATE_KEY) if r.metadata else None
    if rate is not None and (not is_number(rate) or not math.isfinite(float(rate)) or float(rate) <= 0.0):
        raise MeasurementError(
            f"{label}: metadata {SOURCE_RATE_KEY} must be a finite number > 0, got {rate!r}"
        )
    t = np.asarray(r.time, dtype=np.float64)
    if t.ndim != 1:
        raise MeasurementError(f"{label}: column 'time': must be one-dimensional, shape {t.shape}")
    bad = np.flatnonzero(~np.isfinite(t))
    if bad.size:
        raise MeasurementError(f"{label}: column 'time', sample {int(bad[0])}: non-finite value")
    plain, prefixed = set(), set()
    for name in r.channels:
        parsed = car_channel(name) if isinstance(name, str) else None
        if parsed is None or (parsed[0] is None and not is_channel_name(name)):
            raise MeasurementError(
                f"{label}: column {name!r}: not a channel name <body>_<place>_<axis>"
            )
        if parsed[0] is None:
            plain.add(name)
            continue
        if train_cars is None or not 1 <= parsed[0] <= train_cars:
            raise MeasurementError(f"{label}: column {name!r}: car {parsed[0]} is not among the train's cars "
                                   f"(extra_manifest's train_cars: {train_cars})")
        prefixed.add(parsed[1])
    if plain & prefixed:
        raise MeasurementError(f"{label}: channel {sorted(plain & prefixed)[0]} is named both with and without "
                               "a car prefix")
    if not has_carbody_z(r.channels):
        raise MeasurementError(
            f"{label}: no carbody_*_z channel (channels: {', '.join(r.channels)})"
        )
    order = sorted(r.channels, key=_train_channel_key)
    data = np.empty((t.size, len(order)))
    for c, name in enumerate(order):
        data[:, c] = _finite_column(r.channels[name], t, label, name)
    speed = _check_speed_samples(r, t, label)
    check_time(t, label, lambda i: f"sample {i}")
    return t, data, order, speed



def write_measurement(
    folder: str | os.PathLike,
    runs: list[Response],
    vehicle: str | None = None,
    description: str | None = None,
    extra_manifest: dict | None = None,
) -> Path:
    """Write runs as a measured data set (format ``monorail-measurement/1``).

    Parameters
    ----------
    folder : str or path-like
        Target folder, created if needed.
    runs : list of Response
        Runs to write: time in s (uniform, at least 100 Hz, at least 10 s),
        channels in m/s^2 named ``<body>_<place>_<axis>`` with at least one
        ``carbody_*_z``, speed in km/h (> 0). ``metadata["start_position_m"]``
        (track position at time 0, in m) and ``metadata["source_sample_rate_hz"]``
        (the rate of the recording an imported run was resampled from, Hz, > 0) go
        into the manifest when present.
        A run at varying speed carries ``speed_samples_kmh`` (km/h at every
        sample, > 0): it is written as the column ``speed_kmh`` and its mean as
        the manifest's ``speed_kmh`` (``speed_kmh`` of the response must lie
        within 5 % of that mean).
    vehicle : str, optional
        Vehicle name written to the manifest.
    description : str, optional
        Free-text description written to the manifest.
    extra_manifest : dict, optional
        Further top-level manifest keys (notes, ...). It must not contain
        ``format``, ``runs``, ``vehicle`` or ``description``.

    Returns
    -------
    Path
        The data-set folder (what :func:`read_measurement` takes).

    Raises
    ------
    MeasurementError
        If a run would not be readable back (same rules as the reader), if two
        runs share a file name, or if ``extra_manifest`` holds a reserved key.
        Nothing is written in that case.

    Notes
    -----
    File names: ``response.name`` if it ends with ``.csv``, else
    ``run_{speed_kmh:g}kmh.csv`` (``_2``, ``_3``, ... appended when two unnamed
    runs share a speed). Columns: ``time``, then the channels sorted by body
    (carbody, bogie), place (front, centre, rear) and axis (x, y, z), then
    ``speed_kmh`` for a run at varying speed. Data and speed are
    written with 10 significant digits (relative error below 5e-10), time with
    16.

    Every file is written to a temporary name in the folder and moved into
    place with :func:`os.replace`; an existing manifest is removed before the
    first run file is replaced and the new manifest is written last, so an
    interrupted write leaves either no manifest or a complete data set.
    """
    folder = Path(folder)
    runs = list(runs)
    if not runs:
        raise MeasurementError("runs: at least one run is required")
    for k, r in enumerate(runs):
        if not isinstance(r, Response):
            raise MeasurementError(f"runs[{k}]: must be a Response, got {type(r).__name__}")
    extra = dict(extra_manifest or {})
    reserved = {"format", "runs", "vehicle", "description"} & set(extra)
    if reserved:
        raise MeasurementError(
            f"extra_manifest: key(s) {', '.join(sorted(reserved))} "
            "are written by write_measurement"
        )
    if vehicle is not None and not isinstance(vehicle, str):
        raise MeasurementError(f"vehicle: must be a string, got {vehicle!r}")

    # Validate everything before touching the disk.
    for k, r in enumerate(runs):
        speed = r.speed_kmh
        if not is_number(speed) or not math.isfinite(float(speed)) or float(speed) <= 0.0:
            raise MeasurementError(
                f"runs[{k}] ({r.name or 'unnamed'}): speed_kmh must be a finite number > 0, "
                f"got {speed!r}"
            )
    names = _run_file_names(runs)
    prepared = [_check_response(r, name, extra.get("train_cars")) for r, name in zip(runs, names)]

    manifest: dict[str, Any] = {"format": MEASUREMENT_FORMAT}
    if description is not None:
        manifest["description"] = str(description)
    if vehicle is not None:
        manifest["vehicle"] = vehicle
    manifest.update(extra)
    manifest["runs"] = []
    for r, name, (_, _, _, speed) in zip(runs, names, prepared):
        mean = float(r.speed_kmh) if speed is None else float(np.mean(speed))
        entry: dict[str, Any] = {"file": name, "speed_kmh": mean}
        start = r.metadata.get("start_position_m") if r.metadata else None
        if start is not None:
            entry["start_position_m"] = float(start)
        rate = r.metadata.get(SOURCE_RATE_KEY) if r.metadata else None
        if rate is not None:
            entry[SOURCE_RATE_KEY] = float(rate)
        manifest["runs"].append(entry)
    manifest_text = yaml_text(manifest)

    folder.mkdir(parents=True, exist_ok=True)
    manifest_path = folder / MANIFEST_NAME
    if manifest_path.exists():
        manifest_path.unlink()  # never an old manifest over a half-replaced set
    for name, (t, data, order, speed) in zip(names, prepared):
        columns = {"time": t, **{ch: data[:, c] for c, ch in enumerate(order)}}
        if speed is not None:
            columns[SPEED_COLUMN] = speed
        write_columns(folder / name, columns, fmt=[_TIME_FMT] + [_DATA_FMT] * (len(columns) - 1))
        log.debug("wrote %s: %d samples, %d channels", name, t.size, len(order))
    atomic_write_text(manifest_path, manifest_text)
    fsync_folder(folder)
    return folder
