"""Reader and writer of measured data sets, format ``monorail-measurement/1``.

A measured data set is a folder holding ``manifest.yaml`` and one CSV file per
run (one constant speed per run); the format is specified in
``docs/measurement-format.md``. :func:`read_measurement` enforces every rejection
rule of that document and raises :class:`~monorail_exu.errors.MeasurementError`
with a one-line message naming the file and the line, column or key concerned.
:func:`write_measurement` writes a data set that :func:`read_measurement` reads
back to the same :class:`~monorail_exu.response.Response` data.

Conventions of the messages: the header of a run file is line 1, so data row
``i`` (counted from 0) is line ``i + 2``; manifest keys are written as a path,
e.g. ``runs[1].speed_kmh``.
"""
from __future__ import annotations

import io
import logging
import math
import os
import re
import tempfile
import warnings
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path, PurePosixPath
from typing import Any

import numpy as np
import yaml

from monorail_exu.errors import MeasurementError
from monorail_exu.response import CHANNEL_PATTERN, Response, is_channel_name

__all__ = [
    "MEASUREMENT_FORMAT",
    "MANIFEST_NAME",
    "MIN_DURATION_S",
    "MIN_SAMPLE_RATE_HZ",
    "MAX_JITTER",
    "Measurement",
    "read_measurement",
    "write_measurement",
]

log = logging.getLogger(__name__)

#: Value of the manifest's ``format`` key.
MEASUREMENT_FORMAT = "monorail-measurement/1"
#: File name of the manifest inside the data-set folder.
MANIFEST_NAME = "manifest.yaml"
#: Shortest accepted run, in s (n samples times the time step).
MIN_DURATION_S = 10.0
#: Lowest accepted sampling rate, in Hz.
MIN_SAMPLE_RATE_HZ = 100.0
#: Tolerated timing jitter as a fraction of the time step (strictly below it):
#: of every step from the median step, or of every time stamp from the uniform grid.
MAX_JITTER = 0.01

# Relative slack on the duration and rate limits, so that e.g. exactly 1000
# samples at exactly 100 Hz are not rejected because of floating-point rounding.
_LIMIT_RTOL = 1e-9

# Strict decimal number (what the fall-back parser accepts): no '_', no hex.
_NUMBER = re.compile(
    r"[+-]?(?:\d+\.?\d*(?:[eE][+-]?\d+)?|\.\d+(?:[eE][+-]?\d+)?|nan|inf|infinity)",
    re.IGNORECASE,
)
_NAN_TEXT = {"nan", "+nan", "-nan"}

# Stable column order of written files: body, then place, then axis.
_BODY_ORDER = {"carbody": 0, "bogie": 1}
_PLACE_ORDER = {"front": 0, "centre": 1, "rear": 2}
_AXIS_ORDER = {"x": 0, "y": 1, "z": 2}

# Number formats of written files.  Data: 10 significant digits, i.e. a relative
# rounding error below 5e-10.  Time: 16 significant digits (relative error below
# 5e-16), which still prints accumulated grids such as 3 * 0.1 as 0.3.
_DATA_FMT = "%.10g"
_TIME_FMT = "%.16g"


# ----------------------------------------------------------------------------
# Data set
# ----------------------------------------------------------------------------


@dataclass
class Measurement:
    """A measured data set: the runs of one field test.

    Parameters
    ----------
    folder : Path
        Folder of the data set (the one holding ``manifest.yaml``).
    runs : list of Response
        One response per run, in manifest order. ``source`` is
        ``"measurement"``, ``name`` is the run's file name as written in the
        manifest (relative to ``folder``), channels are accelerations in m/s^2,
        time in s, speed in km/h. ``metadata`` holds ``file`` (path of the CSV
        file, as a string) and ``start_position_m`` (track position at time 0,
        in m) when the manifest gives it.
    vehicle : str or None
        Name of the vehicle the model should use, if the manifest names one.
    description : str or None
        Free-text description from the manifest.
    manifest : dict
        The manifest as parsed, unknown keys included.
    """

    folder: Path
    runs: list[Response]
    vehicle: str | None = None
    description: str | None = None
    manifest: dict = field(default_factory=dict)

    @property
    def speeds_kmh(self) -> list[float]:
        """Running speed of every run in km/h, in run order."""
        return [float(r.speed_kmh) for r in self.runs]

    def __iter__(self) -> Iterator[Response]:
        return iter(self.runs)

    def __len__(self) -> int:
        return len(self.runs)


# ----------------------------------------------------------------------------
# Helpers shared by reader and writer
# ----------------------------------------------------------------------------


def _num(x: float) -> str:
    """Format a number for a message: up to 6 significant digits, '50.0' not '50'."""
    s = f"{float(x):.6g}"
    if s.lstrip("+-").isdigit():
        s += ".0"
    return s


def _val(x: float) -> str:
    """Format a data value for a message exactly (shortest round-trip form)."""
    return repr(float(x))


def _is_number(value: Any) -> bool:
    """True for int/float (numpy scalars included) but not for bool."""
    if isinstance(value, (bool, np.bool_)):
        return False
    return isinstance(value, (int, float, np.integer, np.floating))


def _channel_sort_key(name: str) -> tuple[int, int, int]:
    m = CHANNEL_PATTERN.match(name)
    assert m is not None
    body, place, axis = m.groups()
    return _BODY_ORDER[body], _PLACE_ORDER[place], _AXIS_ORDER[axis]


def _has_carbody_z(names) -> bool:
    """True if one of ``names`` is a ``carbody_*_z`` channel."""
    for name in names:
        m = CHANNEL_PATTERN.match(name)
        if m is not None and m.group(1) == "carbody" and m.group(3) == "z":
            return True
    return False


def _grid_deviation(t: np.ndarray) -> float:
    """Largest distance of a time stamp from the least-squares uniform grid, in steps."""
    i = np.arange(t.size, dtype=np.float64)
    i -= i.mean()
    tc = t - t.mean()
    step = float(np.dot(i, tc) / np.dot(i, i))
    if not step > 0.0:
        return math.inf
    return float(np.max(np.abs(tc - step * i))) / step


def _check_time(t: np.ndarray, label: str, where: Callable[[int], str]) -> tuple[float, float]:
    """Check a time vector against the format's rules.

    Parameters
    ----------
    t : ndarray, shape (n,)
        Time in s, finite.
    label : str
        File name that prefixes every message.
    where : callable
        Maps a sample index to its location, e.g. ``lambda i: f"line {i + 2}"``.

    Returns
    -------
    step : float
        Mean time step in s.
    rate : float
        Sampling rate in Hz (inverse of the mean step).

    Raises
    ------
    MeasurementError
        Time not increasing or not uniform, sampling rate below 100 Hz, fewer
        than 10 s of data.
    """
    n = t.size
    if n < 2:
        raise MeasurementError(
            f"{label}: {where(max(n - 1, 0))}, column 'time': {n} sample(s), "
            "at least 2 needed to determine the time step"
        )
    dt = np.diff(t)
    bad = np.flatnonzero(~(dt > 0.0))
    if bad.size:
        i = int(bad[0]) + 1
        raise MeasurementError(
            f"{label}: {where(i)}, column 'time': time not increasing "
            f"({_val(t[i])} after {_val(t[i - 1])})"
        )
    # Uniform sampling, jitter below 1 % of the step tolerated. "Jitter" is read
    # both ways: every step within 1 % of the nominal (median) step, or every
    # time stamp within 1 % of a step from the least-squares uniform grid.
    nominal = float(np.median(dt))
    dev = np.abs(dt - nominal)
    bad = np.flatnonzero(dev >= MAX_JITTER * nominal)
    if bad.size and _grid_deviation(t) >= MAX_JITTER:
        k = int(bad[0])
        i = k + 1
        raise MeasurementError(
            f"{label}: {where(i)}, column 'time': time not uniform (step {_num(dt[k])} s "
            f"from {_val(t[i - 1])} to {_val(t[i])}, nominal step {_num(nominal)} s: "
            f"deviation {_num(100.0 * dev[k] / nominal)} %, jitter below "
            f"{MAX_JITTER * 100.0:g} % of the step tolerated)"
        )
    step = float(t[-1] - t[0]) / (n - 1)
    rate = 1.0 / step
    if rate < MIN_SAMPLE_RATE_HZ * (1.0 - _LIMIT_RTOL):
        raise MeasurementError(
            f"{label}: sampling rate {_num(rate)} Hz, at least {MIN_SAMPLE_RATE_HZ:g} Hz required"
        )
    duration = n * step
    if duration < MIN_DURATION_S * (1.0 - _LIMIT_RTOL):
        raise MeasurementError(
            f"{label}: {_num(duration)} s of data, at least {MIN_DURATION_S:g} s required"
        )
    return step, rate


# ----------------------------------------------------------------------------
# Reader
# ----------------------------------------------------------------------------


def _decode(path: Path, label: str) -> str:
    """Read a text file as UTF-8 (an optional BOM is dropped), newlines normalised."""
    data = path.read_bytes()
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        raise MeasurementError(f"{label}: line {line}: not UTF-8 text ({exc.reason})") from None
    if "\r" in text:
        text = text.replace("\r\n", "\n").replace("\r", "\n")
    return text


def _load_manifest(folder: Path) -> dict:
    path = folder / MANIFEST_NAME
    if not folder.is_dir():
        raise MeasurementError(f"{MANIFEST_NAME}: data-set folder {str(folder)!r} not found")
    if not path.is_file():
        raise MeasurementError(f"{MANIFEST_NAME}: missing in folder {str(folder)!r}")
    text = _decode(path, MANIFEST_NAME)
    try:
        raw = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}: " if mark is not None else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise MeasurementError(f"{MANIFEST_NAME}: {where}invalid YAML ({problem})") from None
    if not isinstance(raw, dict):
        raise MeasurementError(
            f"{MANIFEST_NAME}: top level must be a mapping with 'format' and 'runs', "
            f"got {type(raw).__name__}"
        )
    return raw


def _manifest_number(entry: dict, key: str, where: str, required: bool) -> float | None:
    """A finite number from a manifest entry, or None when absent and optional."""
    if key not in entry or entry[key] is None:
        if required:
            raise MeasurementError(f"{MANIFEST_NAME}: {where}.{key}: missing")
        return None
    value = entry[key]
    if not _is_number(value):
        raise MeasurementError(
            f"{MANIFEST_NAME}: {where}.{key}: must be a number, got {value!r}"
        )
    value = float(value)
    if not math.isfinite(value):
        raise MeasurementError(
            f"{MANIFEST_NAME}: {where}.{key}: must be a finite number, got {value!r}"
        )
    return value


def _parse_manifest(raw: dict) -> tuple[list[dict], str | None, str | None]:
    """Validate the manifest; return the run entries, the vehicle and the description."""
    if "format" not in raw:
        raise MeasurementError(
            f"{MANIFEST_NAME}: format: missing, expected {MEASUREMENT_FORMAT!r}"
        )
    if raw["format"] != MEASUREMENT_FORMAT:
        raise MeasurementError(
            f"{MANIFEST_NAME}: format: unknown format {raw['format']!r}, "
            f"expected {MEASUREMENT_FORMAT!r}"
        )

    vehicle = raw.get("vehicle")
    if vehicle is not None and not isinstance(vehicle, str):
        raise MeasurementError(
            f"{MANIFEST_NAME}: vehicle: must be a string (a vehicle name), got {vehicle!r}"
        )
    description = raw.get("description")
    if description is not None and not isinstance(description, str):
        description = str(description)  # free text: a bare number or date is text too

    if "runs" not in raw or raw["runs"] is None:
        raise MeasurementError(f"{MANIFEST_NAME}: runs: missing")
    runs = raw["runs"]
    if not isinstance(runs, list) or not runs:
        raise MeasurementError(
            f"{MANIFEST_NAME}: runs: must be a non-empty list of runs, got {runs!r}"
        )

    entries = []
    for k, entry in enumerate(runs):
        where = f"runs[{k}]"
        if not isinstance(entry, dict):
            raise MeasurementError(
                f"{MANIFEST_NAME}: {where}: must be a mapping with 'file' and 'speed_kmh', "
                f"got {entry!r}"
            )
        if "file" not in entry or entry["file"] is None:
            raise MeasurementError(f"{MANIFEST_NAME}: {where}.file: missing")
        file = entry["file"]
        if not isinstance(file, str):
            raise MeasurementError(
                f"{MANIFEST_NAME}: {where}.file: must be a string, got {file!r}"
            )
        if not file.strip():
            raise MeasurementError(f"{MANIFEST_NAME}: {where}.file: empty file name")
        speed = _manifest_number(entry, "speed_kmh", where, required=True)
        if speed <= 0.0:
            raise MeasurementError(
                f"{MANIFEST_NAME}: {where}.speed_kmh: must be > 0, got {_val(speed)}"
            )
        start = _manifest_number(entry, "start_position_m", where, required=False)
        entries.append({"file": file, "speed_kmh": speed, "start_position_m": start})
    return entries, vehicle, description


def _cell_problem(text: str) -> str | None:
    """Why a cell is not a number, or None if it parses."""
    s = text.strip()
    if not s:
        return "empty cell"
    if _NUMBER.fullmatch(s) is None:
        return f"non-numeric value {s!r}"
    return None


def _parse_slow(lines: list[str], cols: list[int], header: list[str], label: str) -> np.ndarray:
    """Parse the columns ``cols`` block by block, cell by cell where a block fails.

    Raises on the first empty, non-numeric or non-finite cell in file order
    (line by line, left to right); returns the values if there is none.
    """
    out = np.empty((len(lines), len(cols)))
    block = 4096
    for start in range(0, len(lines), block):
        chunk = lines[start : start + block]
        fast = _loadtxt("\n".join(chunk), cols, (len(chunk), len(cols)))
        if fast is not None and np.isfinite(fast).all():
            out[start : start + len(chunk)] = fast
            continue
        for i, line in enumerate(chunk, start):
            fields = line.split(",")
            for c, j in enumerate(cols):
                problem = _cell_problem(fields[j])
                if problem is None:
                    out[i, c] = value = float(fields[j])
                    if math.isnan(value):
                        problem = "NaN"
                    elif math.isinf(value):
                        problem = f"non-finite value {fields[j].strip()!r}"
                if problem is not None:
                    raise MeasurementError(
                        f"{label}: column {header[j]!r}, line {i + 2}: {problem}"
                    )
    return out


def _loadtxt(body: str, usecols: list[int] | None, shape: tuple[int, int]) -> np.ndarray | None:
    """Fast C parse of the data rows; None if it fails or skipped a line."""
    try:
        values = np.loadtxt(
            io.StringIO(body), delimiter=",", usecols=usecols, dtype=np.float64,
            comments=None, ndmin=2,
        )
    except ValueError:
        return None
    # loadtxt skips blank lines silently: a row count off means a bad line.
    return values if values.shape == shape else None


def _check_field_counts(lines: list[str], ncol: int, label: str) -> None:
    commas = np.fromiter((line.count(",") for line in lines), dtype=np.int64, count=len(lines))
    bad = np.flatnonzero(commas != ncol - 1)
    if bad.size:
        i = int(bad[0])
        if not lines[i].strip():
            raise MeasurementError(f"{label}: line {i + 2}: empty line")
        raise MeasurementError(
            f"{label}: line {i + 2}: {int(commas[i]) + 1} fields, the header has {ncol}"
        )


def _check_ignored_cells(lines: list[str], cols: list[int], header: list[str], label: str) -> None:
    """Ignored columns are not parsed, but an empty or NaN cell is an error there too."""
    for i, line in enumerate(lines):
        fields = line.split(",")
        for j in cols:
            s = fields[j].strip()
            if not s or s.lower() in _NAN_TEXT:
                what = "NaN" if s else "empty cell"
                raise MeasurementError(f"{label}: column {header[j]!r}, line {i + 2}: {what}")


def _read_run_file(path: Path, label: str) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Parse and validate one run file; return time in s and channels in m/s^2."""
    text = _decode(path, label)
    cut = text.find("\n")
    header_line, body = (text, "") if cut < 0 else (text[:cut], text[cut + 1 :])
    if not header_line.strip():
        raise MeasurementError(f"{label}: line 1: empty header, expected 'time' and channels")

    # -- header ------------------------------------------------------------
    header = [h.strip() for h in header_line.split(",")]
    ncol = len(header)
    seen: dict[str, int] = {}
    for j, name in enumerate(header):
        if (name == "time" or is_channel_name(name)) and name in seen:
            raise MeasurementError(
                f"{label}: line 1, column {name!r}: duplicate column "
                f"(fields {seen[name] + 1} and {j + 1})"
            )
        seen.setdefault(name, j)
    if "time" not in seen:
        raise MeasurementError(
            f"{label}: line 1: no 'time' column (header: {header_line.strip()!r})"
        )
    channel_cols = [j for j, name in enumerate(header) if is_channel_name(name)]
    ignored_cols = [
        j for j, name in enumerate(header) if name != "time" and not is_channel_name(name)
    ]
    for j in ignored_cols:
        msg = (
            f"{label}: line 1, column {header[j]!r} (field {j + 1}): not a channel name "
            "<body>_<place>_<axis>, column ignored"
        )
        log.warning(msg)
        warnings.warn(msg, UserWarning, stacklevel=3)
    if not _has_carbody_z(header[j] for j in channel_cols):
        raise MeasurementError(
            f"{label}: line 1: no carbody_*_z channel (columns: {', '.join(header)})"
        )

    # -- data rows ---------------------------------------------------------
    body = body.rstrip()  # trailing newline(s) / blank lines at the end of the file
    if not body:
        raise MeasurementError(f"{label}: line 2: no data rows after the header")
    nrow = body.count("\n") + 1
    used = [seen["time"], *channel_cols]
    values = None
    if not ignored_cols:
        # Fast path: the C parser checks the field count of every row itself.
        full = _loadtxt(body, None, (nrow, ncol))
        if full is not None:
            values = full[:, used]
    if values is None or ignored_cols:
        # Ignored columns, or something is wrong: find it line by line.
        lines = body.split("\n")
        _check_field_counts(lines, ncol, label)
        if values is None:
            values = _loadtxt(body, used, (nrow, len(used)))
        if values is None:
            values = _parse_slow(lines, used, header, label)
        if ignored_cols:
            _check_ignored_cells(lines, ignored_cols, header, label)
    nonfinite = ~np.isfinite(values)
    if nonfinite.any():
        i, c = (int(v) for v in np.argwhere(nonfinite)[0])  # the first in file order
        x = values[i, c]
        what = "NaN" if np.isnan(x) else f"non-finite value {_val(x)!r}"
        raise MeasurementError(f"{label}: column {header[used[c]]!r}, line {i + 2}: {what}")

    # -- time --------------------------------------------------------------
    t = np.ascontiguousarray(values[:, 0])
    _check_time(t, label, lambda i: f"line {i + 2}")
    channels = {
        header[j]: np.ascontiguousarray(values[:, c + 1]) for c, j in enumerate(channel_cols)
    }
    return t, channels


def read_measurement(folder: str | os.PathLike) -> Measurement:
    """Read and validate a measured data set (format ``monorail-measurement/1``).

    Parameters
    ----------
    folder : str or path-like
        Folder holding ``manifest.yaml`` and the run files (a path to the
        ``manifest.yaml`` itself is accepted too).

    Returns
    -------
    Measurement
        The runs in manifest order: time in s, channels (accelerations in
        m/s^2, gravity removed) as float64 arrays, speed in km/h. Columns whose
        names do not follow ``<body>_<place>_<axis>`` are left out.

    Raises
    ------
    MeasurementError
        On the first violation of the format, with a one-line message naming
        the file and the line, column or manifest key: missing manifest or run
        file; missing or unknown ``format``; ``runs`` not a non-empty list; a
        ``file`` that is missing or not a string; a missing, non-numeric or
        non-positive ``speed_kmh``; a ``time`` column that is missing,
        non-numeric, not increasing or not uniform (jitter below 1 % of the
        step is tolerated: either every step deviates from the median step by
        less than 1 %, or every time stamp lies within 1 % of a step from the
        least-squares uniform grid); empty, non-numeric or NaN cells; a row
        with the wrong number of fields; a sampling rate below 100 Hz; fewer
        than 10 s of data (n samples times the mean step); no ``carbody_*_z``
        channel.

    Warns
    -----
    UserWarning
        For every column whose name is neither ``time`` nor a channel name; the
        column is ignored (the warning is logged too).

    Notes
    -----
    Unknown manifest keys are allowed and kept in :attr:`Measurement.manifest`.
    """
    folder = Path(folder)
    if folder.name == MANIFEST_NAME and folder.is_file():
        folder = folder.parent
    raw = _load_manifest(folder)
    entries, vehicle, description = _parse_manifest(raw)

    runs = []
    for k, entry in enumerate(entries):
        file = entry["file"]
        path = folder / file
        if not path.is_file():
            what = "not a file" if path.exists() else "run file missing"
            raise MeasurementError(f"{file}: {what} (listed in {MANIFEST_NAME} runs[{k}].file)")
        t, channels = _read_run_file(path, file)
        metadata: dict[str, Any] = {"file": str(path)}
        if entry["start_position_m"] is not None:
            metadata["start_position_m"] = entry["start_position_m"]
        runs.append(
            Response(
                time=t,
                channels=channels,
                speed_kmh=entry["speed_kmh"],
                source="measurement",
                name=file,
                metadata=metadata,
            )
        )
        log.debug("read %s: %d samples, %d channels", file, t.size, len(channels))
    return Measurement(
        folder=folder, runs=runs, vehicle=vehicle, description=description, manifest=raw
    )


# ----------------------------------------------------------------------------
# Writer
# ----------------------------------------------------------------------------


def _plain(value: Any) -> Any:
    """Convert numpy scalars/arrays and tuples into plain YAML-safe Python objects."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return _plain(value.tolist())
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, Path):
        return str(value)
    return value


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


def _check_response(r: Response, label: str) -> tuple[np.ndarray, np.ndarray, list[str]]:
    """Validate a response for writing; return time, data matrix and channel order."""
    start = r.metadata.get("start_position_m") if r.metadata else None
    if start is not None and (not _is_number(start) or not math.isfinite(float(start))):
        raise MeasurementError(
            f"{label}: metadata start_position_m must be a finite number, got {start!r}"
        )
    t = np.asarray(r.time, dtype=np.float64)
    if t.ndim != 1:
        raise MeasurementError(f"{label}: column 'time': must be one-dimensional, shape {t.shape}")
    bad = np.flatnonzero(~np.isfinite(t))
    if bad.size:
        raise MeasurementError(f"{label}: column 'time', sample {int(bad[0])}: non-finite value")
    for name in r.channels:
        if not isinstance(name, str) or not is_channel_name(name):
            raise MeasurementError(
                f"{label}: column {name!r}: not a channel name <body>_<place>_<axis>"
            )
    if not _has_carbody_z(r.channels):
        raise MeasurementError(
            f"{label}: no carbody_*_z channel (channels: {', '.join(r.channels)})"
        )
    order = sorted(r.channels, key=_channel_sort_key)
    data = np.empty((t.size, len(order)))
    for c, name in enumerate(order):
        x = np.asarray(r.channels[name], dtype=np.float64)
        if x.shape != t.shape:
            raise MeasurementError(
                f"{label}: column {name!r}: {x.shape} samples, time has {t.shape}"
            )
        bad = np.flatnonzero(~np.isfinite(x))
        if bad.size:
            what = "NaN" if np.isnan(x[bad[0]]) else "non-finite value"
            raise MeasurementError(f"{label}: column {name!r}, sample {int(bad[0])}: {what}")
        data[:, c] = x
    _check_time(t, label, lambda i: f"sample {i}")
    return t, data, order


def _atomic_write(path: Path, write: Callable[[io.TextIOBase], None]) -> None:
    """Write a text file through a temporary file in the same folder and os.replace."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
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


def _fsync_dir(folder: Path) -> None:
    """Make the renames durable (POSIX; a no-op where directories cannot be opened)."""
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
        (track position at time 0, in m) goes into the manifest when present.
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
    (carbody, bogie), place (front, centre, rear) and axis (x, y, z). Data are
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
        if not _is_number(speed) or not math.isfinite(float(speed)) or float(speed) <= 0.0:
            raise MeasurementError(
                f"runs[{k}] ({r.name or 'unnamed'}): speed_kmh must be a finite number > 0, "
                f"got {speed!r}"
            )
    names = _run_file_names(runs)
    prepared = [_check_response(r, name) for r, name in zip(runs, names)]

    manifest: dict[str, Any] = {"format": MEASUREMENT_FORMAT}
    if description is not None:
        manifest["description"] = str(description)
    if vehicle is not None:
        manifest["vehicle"] = vehicle
    manifest.update(_plain(extra))
    manifest["runs"] = []
    for r, name in zip(runs, names):
        entry: dict[str, Any] = {"file": name, "speed_kmh": float(r.speed_kmh)}
        start = r.metadata.get("start_position_m") if r.metadata else None
        if start is not None:
            entry["start_position_m"] = float(start)
        manifest["runs"].append(entry)
    manifest_text = yaml.safe_dump(manifest, sort_keys=False, allow_unicode=True)

    folder.mkdir(parents=True, exist_ok=True)
    manifest_path = folder / MANIFEST_NAME
    if manifest_path.exists():
        manifest_path.unlink()  # never an old manifest over a half-replaced set
    for name, (t, data, order) in zip(names, prepared):
        matrix = np.column_stack([t, data])
        fmt = [_TIME_FMT] + [_DATA_FMT] * len(order)
        header = ",".join(["time", *order])

        def write_csv(fh, matrix=matrix, fmt=fmt, header=header):
            fh.write(header + "\n")
            np.savetxt(fh, matrix, fmt=fmt, delimiter=",", newline="\n")

        _atomic_write(folder / name, write_csv)
        log.debug("wrote %s: %d samples, %d channels", name, t.size, len(order))
    _atomic_write(manifest_path, lambda fh: fh.write(manifest_text))
    _fsync_dir(folder)
    return folder
