"""From a recording and its import map to the runs of a measured data set.

Per mapped channel: the values are scaled to m/s^2 (``g`` = 9.80665 m/s^2, ``mm/s^2``)
and multiplied by the map's sign; the speed is scaled to km/h (``m/s`` x 3.6) or is
the map's constant. Channels of different rates are brought onto one uniform time
base: the fastest acceleration channel's rate (or the map's ``sample_rate_hz``) over
the span every mapped channel covers. A channel's samples are first changed in rate
by the rational factor up/down with :func:`scipy.signal.resample_poly` — a polyphase
FIR low-pass (:func:`anti_alias_filter`: Kaiser window, beta 9) at the lower of the
two Nyquist frequencies, applied without delay, so no component above the new
Nyquist frequency folds back and amplitude and phase are kept in the pass band (a
straight-line trend is taken out before and put back after, so a 1 g offset or a
speed ramp does not leak into the filter's images); a channel whose time stamps
jitter by more than 1 % of a step is first interpolated linearly onto a uniform grid
at its own mean rate. The result is then shifted onto the common grid by a cubic
spline (its start rarely falls on the grid); a channel already on the grid is taken
as it is, sample for sample. A speed channel sampled no faster than the grid is
interpolated linearly instead (nothing can alias; it keeps its ends and stays within
its samples' range). The recording is cut into the map's runs (default: one
run, the whole span). A channel whose rate changes loses FILTER_HALF_LENGTH * max(up, down)
/ up source samples at each end (:func:`edge_s`, e.g. 0.32 s of a 100 Hz channel brought to
200 Hz), where the filter would see its padding instead of the signal. In every run each
acceleration channel's mean is subtracted (``remove_offset``, default on): that removes
gravity and the offsets of DC-coupled accelerometers — and any true mean acceleration of
the run, such as a traction force's on the x axis. The speed keeps its values. Where the
file declares a channel's unit and it differs from the map's, a warning is logged and
the map's unit is used.
"""
from __future__ import annotations

import logging
import math
from fractions import Fraction

import numpy as np
from scipy.interpolate import make_interp_spline
from scipy.signal import resample_poly

from monorail_exu.analysis.resampling import FILTER_HALF_LENGTH, anti_alias_filter
from monorail_exu.errors import CaseError, MeasurementError
from monorail_exu.files.measurement_format import MAX_JITTER, MIN_DURATION_S, format_number, format_value
from monorail_exu.importers.import_map import ACCELERATION_UNITS, SPEED_UNITS, ImportMap
from monorail_exu.importers.recording import Recording
from monorail_exu.response import Response

__all__ = ["convert_recording", "edge_s", "resample_onto", "run_file_name"]

log = logging.getLogger("monorail_exu.importers")

#: Spellings of units that loggers declare, as the map's unit they mean.
_UNIT_SPELLINGS = {"m/s^2": "m/s^2", "m/s²": "m/s^2", "m/s2": "m/s^2", "m/s/s": "m/s^2", "m/(s^2)": "m/s^2",
                   "g": "g", "g0": "g", "gn": "g", "mm/s^2": "mm/s^2", "mm/s²": "mm/s^2", "mm/s2": "mm/s^2",
                   "km/h": "km/h", "kph": "km/h", "kmh": "km/h", "m/s": "m/s"}

#: Largest denominator of the rational rate change up/down of one channel.
MAX_RATE_DENOMINATOR = 1000
#: Relative difference from the exact rate ratio that a simpler ratio may have.
RATE_TOLERANCE = 1e-4
# A time stamp closer to a grid point than this fraction of a step is on it.
_ON_GRID = 1e-6


def run_file_name(k: int) -> str:
    """File name of the k-th run (from 0) of an imported data set."""
    return f"run_{k + 1:02d}.csv"


def _warn_on_declared_unit(recording: Recording, name: str, unit: str, where: str) -> None:
    """Log a warning where the file declares a known unit other than the map's (the map wins)."""
    declared = recording.unit(name) if recording.has(name) else None
    if not declared:
        return
    meant = _UNIT_SPELLINGS.get(declared.replace(" ", "").lower())
    if meant is not None and meant != unit:
        log.warning("%s: channel %r is declared in %s, the map (%s) says %s; the map's unit is used",
                    recording.label, name, declared, where, unit)


def _checked_signal(recording: Recording, name: str, time_name: str | None, where: str):
    """Time and values of a source channel, refused if they are not a usable time series."""
    recording.require(name, where)
    x = recording.values(name)
    t = recording.time(name, time_name, where)
    label = recording.label
    if t.size != x.size:
        raise MeasurementError(
            f"{label}: channel {name!r}: {x.size} samples but its time base has {t.size} ({where})"
        )
    if x.size < 2:
        raise MeasurementError(f"{label}: channel {name!r}: {x.size} sample(s), a channel needs at least 2")
    bad = np.flatnonzero(~np.isfinite(t))
    if bad.size:
        raise MeasurementError(f"{label}: channel {name!r}: time at sample {int(bad[0])} is not a finite number")
    back = np.flatnonzero(~(np.diff(t) > 0.0))
    if back.size:
        i = int(back[0]) + 1
        raise MeasurementError(
            f"{label}: channel {name!r}: time runs backwards at sample {i} ({format_value(t[i])} s after "
            f"{format_value(t[i - 1])} s)"
            if t[i] < t[i - 1] else
            f"{label}: channel {name!r}: time stands still at sample {i} ({format_value(t[i])} s twice)"
        )
    bad = np.flatnonzero(~np.isfinite(x))
    if bad.size:
        i = int(bad[0])
        raise MeasurementError(
            f"{label}: channel {name!r}: {'NaN' if np.isnan(x[i]) else 'non-finite value'} at sample {i} "
            f"({format_value(t[i])} s)"
        )
    return t, x


def _uniform(t: np.ndarray, x: np.ndarray) -> tuple[float, float, np.ndarray]:
    """Start, step and values of a channel on a uniform grid at its own mean rate."""
    step = float(t[-1] - t[0]) / (t.size - 1)
    grid = t[0] + step * np.arange(t.size)
    if np.max(np.abs(t - grid)) < MAX_JITTER * step:
        return float(t[0]), step, x
    return float(t[0]), step, np.interp(grid, t, x)


def _rate_change(step: float, target: float) -> tuple[int, int]:
    """up, down of the rate change from time step ``step`` to ``target``.

    The simplest ratio (smallest denominator, up to 1000) within 1e-4 of the exact one, so
    that a logger clock off by a few ppm (500.01 Hz) is not resampled by 39999/100000 with a
    filter of millions of taps; what the ratio misses, the spline onto the grid absorbs.
    """
    exact = step / target
    for denominator in range(1, MAX_RATE_DENOMINATOR + 1):
        ratio = Fraction(exact).limit_denominator(denominator)
        if abs(float(ratio) - exact) <= RATE_TOLERANCE * exact:
            break
    return ratio.numerator, ratio.denominator


def edge_s(t: np.ndarray, rate: float) -> float:
    """Time at either end of a channel that a rate change to ``rate`` spoils, s.

    The filter of :func:`anti_alias_filter` reaches FILTER_HALF_LENGTH * max(up, down) / up
    source samples to each side; at the ends it sees the padding instead of the signal. Zero
    for a channel that keeps its rate.
    """
    step = float(t[-1] - t[0]) / (t.size - 1)
    up, down = _rate_change(step, 1.0 / rate)
    if (up, down) == (1, 1):
        return 0.0
    return FILTER_HALF_LENGTH * max(up, down) / up * step


def _change_rate(y: np.ndarray, up: int, down: int) -> np.ndarray:
    """Samples at up/down times the rate: the straight-line trend (offsets, gravity, a speed ramp)
    is taken out, the rest resampled by :func:`scipy.signal.resample_poly` (zero delay), the trend put back."""
    i = np.arange(y.size, dtype=np.float64)
    slope, intercept = np.polyfit(i, y, 1)
    rest = resample_poly(y - (intercept + slope * i), up, down, window=anti_alias_filter(up, down), padtype="line")
    j = np.arange(rest.size) * (down / up)
    return rest + intercept + slope * j


def resample_onto(t: np.ndarray, x: np.ndarray, grid: np.ndarray) -> np.ndarray:
    """Values of one channel on a uniform time grid, anti-aliased.

    Parameters
    ----------
    t, x : ndarray, shape (n,)
        The channel's time (s, increasing) and values.
    grid : ndarray, shape (m,)
        Uniform target times, s, inside ``[t[0], t[-1]]``.

    Returns
    -------
    ndarray, shape (m,)
        The values at ``grid``: a rate change by :func:`scipy.signal.resample_poly`
        (the FIR low-pass of :func:`anti_alias_filter`, zero delay,
        ``padtype="line"`` so the ends do not ring), then a cubic spline onto the
        grid; exactly ``x`` where ``t`` already lies on the grid.
    """
    start, step, y = _uniform(t, x)
    target = float(grid[1] - grid[0])
    up, down = _rate_change(step, target)
    if (up, down) != (1, 1):
        y = _change_rate(y, up, down)
        step = step * down / up
    offset = (grid[0] - start) / step
    k0 = int(round(offset))
    if (abs(offset - k0) < _ON_GRID and abs(step - target) < _ON_GRID * target / max(grid.size, 1)
            and k0 >= 0 and k0 + grid.size <= y.size):
        return np.ascontiguousarray(y[k0:k0 + grid.size])
    ty = start + step * np.arange(y.size)
    return make_interp_spline(ty, y, k=3)(np.clip(grid, ty[0], ty[-1]))


def _common_grid(times: list[tuple[np.ndarray, float]], rate: float) -> np.ndarray:
    """Uniform grid at ``rate`` over the span every channel covers, less the ends a rate change
    spoils (``times`` holds each channel's time and that edge, s); the channels' own time vector
    if all share one at that rate."""
    first = times[0][0]
    step = 1.0 / rate
    if all(t is first or (t.size == first.size and np.array_equal(t, first)) for t, _ in times):
        start, own, _ = _uniform(first, first)
        grid = start + own * np.arange(first.size)
        if abs(own - step) < 1e-9 * step and np.max(np.abs(first - grid)) < MAX_JITTER * own:
            return first.copy()
    start = max(float(t[0]) + edge for t, edge in times)
    end = min(float(t[-1]) - edge for t, edge in times)
    n = int(math.floor((end - start) / step * (1.0 + 1e-12))) + 1
    return start + step * np.arange(max(n, 0))


def _rate(t: np.ndarray) -> float:
    return (t.size - 1) / float(t[-1] - t[0])


def convert_recording(recording: Recording, import_map: ImportMap, map_label: str) -> list[Response]:
    """The runs of a recording as the map defines them.

    Parameters
    ----------
    recording : Recording
        The opened source file.
    import_map : ImportMap
        The validated map.
    map_label : str
        The map file as named in messages.

    Returns
    -------
    list of Response
        One run per window of the map (``run_01.csv``, ...): time in s (the
        recording's own), channels in m/s^2 (offsets removed unless the map says
        not to), speed in km/h — per sample (``speed_samples_kmh``, mean in
        ``speed_kmh``) from a speed channel, or the map's constant.

    Raises
    ------
    MeasurementError
        A source channel that is missing, not numeric, without a time base,
        whose time runs backwards, or with NaN; a speed sample that is not > 0.
    CaseError
        A run window outside the recording; a sampling rate below 100 Hz.
    """
    accelerations: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    for source, entry in import_map.channels.items():
        where = f"{map_label} channels.{source}"
        t, x = _checked_signal(recording, source, entry.time, where)
        _warn_on_declared_unit(recording, source, entry.unit, where)
        accelerations[entry.channel] = (t, x * (ACCELERATION_UNITS[entry.unit] * entry.sign))
    speed = import_map.speed
    speed_signal = None
    if speed.source is not None:
        t, v = _checked_signal(recording, speed.source, speed.time, f"{map_label} speed.source")
        _warn_on_declared_unit(recording, speed.source, speed.unit, f"{map_label} speed.unit")
        speed_signal = (t, v * SPEED_UNITS[speed.unit])

    fastest = max(_rate(t) for t, _ in accelerations.values())
    rate = import_map.sample_rate_hz if import_map.sample_rate_hz is not None else fastest
    if import_map.sample_rate_hz is None and rate < 100.0 * (1.0 - 1e-9):
        raise CaseError(
            f"{map_label}: channels: the fastest acceleration channel is sampled at {format_number(rate)} Hz, "
            "a measured data set needs at least 100 Hz"
        )
    times = [(t, edge_s(t, rate)) for t, _ in accelerations.values()]
    # A speed sampled no faster than the grid is interpolated linearly: nothing to alias, no
    # filter ends to cut (a 10 Hz tachometer would lose 3.2 s at each end), a ramp stays exact.
    speed_linear = speed_signal is not None and _rate(speed_signal[0]) <= rate * (1.0 + 1e-9)
    if speed_signal is not None:
        times.append((speed_signal[0], 0.0 if speed_linear else edge_s(speed_signal[0], rate)))
    grid = _common_grid(times, rate)
    if grid.size < 2:
        raise MeasurementError(f"{recording.label}: the mapped channels share no common stretch of time")
    on_grid = {name: resample_onto(t, x, grid) for name, (t, x) in accelerations.items()}
    speed_on_grid = None
    if speed_signal is not None:
        speed_on_grid = np.interp(grid, *speed_signal) if speed_linear else resample_onto(*speed_signal, grid)

    step = 1.0 / rate
    windows = import_map.runs or [None]
    runs = []
    for k, window in enumerate(windows):
        if window is None:
            take = np.arange(grid.size)
        else:
            span = f"{format_number(grid[0])}-{format_number(grid[-1] + step)} s"
            # n samples cover n steps: the last one stands for the step up to grid[-1] + step.
            if window.start_s < grid[0] - 0.5 * step or window.end_s > grid[-1] + step * (1.0 + 1e-9):
                raise CaseError(
                    f"{map_label}: runs[{k}]: {format_number(window.start_s)}-{format_number(window.end_s)} s "
                    f"lies outside the recording ({span}, the time every mapped channel covers)"
                )
            take = np.flatnonzero((grid >= window.start_s - 0.5 * step) & (grid < window.end_s - 0.5 * step))
        t = np.ascontiguousarray(grid[take])
        if t.size * step < MIN_DURATION_S * (1.0 - 1e-9):
            where = f"{map_label}: runs[{k}]" if window is not None else recording.label
            raise CaseError(
                f"{where}: {format_number(t.size * step)} s of data that every mapped channel covers, a run needs "
                f"at least {MIN_DURATION_S:g} s"
            )
        channels = {}
        for name, x in on_grid.items():
            y = x[take]
            channels[name] = y - np.mean(y) if import_map.remove_offset else np.ascontiguousarray(y)
        name = run_file_name(k)
        if speed_on_grid is None:
            runs.append(Response(time=t, channels=channels, speed_kmh=float(speed.constant_kmh),
                                 source="measurement", name=name))
            continue
        v = np.ascontiguousarray(speed_on_grid[take])
        bad = np.flatnonzero(~(v > 0.0))
        if bad.size:
            i = int(bad[0])
            raise MeasurementError(
                f"{recording.label}: channel {speed.source!r}: speed {format_number(v[i])} km/h at "
                f"{format_number(t[i])} s (run {k + 1}); every sample of a run must be > 0 — cut the standstill "
                f"out with 'runs:' in {map_label}"
            )
        runs.append(Response(time=t, channels=channels, speed_kmh=float(np.mean(v)), source="measurement",
                             name=name, speed_samples_kmh=v))
    return runs
