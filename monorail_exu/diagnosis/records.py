"""Measured records of a diagnosis: whole runs, and the fit / hold-out pieces.

A *record* is a run, or a time slice of one, with its Welch PSD per channel. The gap
map and the peak search use the whole runs; the hypotheses are fitted on the FIT
records and judged on the HOLD-OUT records. With two or more speeds the runs are
split by speed (alternate speeds: the lowest is fitted, the next held out, ...); a
single run is cut in time, its first half fitted and its second half held out
(``run_60kmh.csv[0:20]``, seconds). Runs at varying speed (a per-sample speed column):
:func:`build_varying_speed_records` (docs/diagnosis-output.md, "Runs at varying speed").
"""
from __future__ import annotations

import logging
from dataclasses import dataclass, field

import numpy as np

from monorail_exu.diagnosis.spectra import SEGMENT_S, WelchGrid, measured_psd, welch_grid
from monorail_exu.errors import MeasurementError
from monorail_exu.files.measurement import Measurement
from monorail_exu.response import Response

log = logging.getLogger(__name__)

#: Fewest Welch segments a record of the diagnosis must give (4 s, 50 %: 10 s).
MIN_SEGMENTS = 4


def min_duration_s(segments: int = MIN_SEGMENTS) -> float:
    """Shortest record with ``segments`` Welch segments of 4 s at 50 % overlap, s."""
    return SEGMENT_S * (1 + 0.5 * (segments - 1))


@dataclass
class Record:
    """One measured record (a run or a time slice of it) and its Welch spectra.

    Attributes
    ----------
    name : str
        ``run_60kmh.csv`` or ``run_60kmh.csv[0:20]``.
    run : str
        The run's file name.
    run_index : int
        Index of the run in the measurement.
    speed_kmh : float
        km/h.
    fs : float
        Sampling rate, Hz.
    t0_s : float
        Start of the slice within the run, s.
    channels : list of str
        Channels of the record the model can produce.
    data : dict of str to ndarray
        Acceleration per channel, m/s^2.
    grid : WelchGrid
    psd : ndarray, shape (n_channels, n_frequencies)
        Measured one-sided Welch PSD on ``grid.frequency_hz``, (m/s^2)^2/Hz.
    start_position_m : float or None
        Track position of the car centre at the record's first sample, m (None when the
        manifest gives none: positions then count from the start of the run).
    role : str
        ``run``, ``fit`` or ``holdout``.
    speed_samples_kmh : ndarray or None
        A record of a run at varying speed: its speed at every sample, km/h (None at a
        constant speed).
    """

    name: str
    run: str
    run_index: int
    speed_kmh: float
    fs: float
    t0_s: float
    channels: list[str]
    data: dict = field(repr=False)
    grid: WelchGrid = field(repr=False)
    psd: np.ndarray = field(repr=False)
    start_position_m: float | None = None
    role: str = "run"
    channel_index: np.ndarray = field(default=None, repr=False)
    speed_samples_kmh: np.ndarray | None = field(default=None, repr=False)

    @property
    def speed(self) -> float:
        """m/s."""
        return self.speed_kmh / 3.6

    @property
    def n_segments(self) -> int:
        return self.grid.n_segments

    @property
    def duration_s(self) -> float:
        return self.grid.n_samples / self.fs

    @property
    def band_psd(self) -> np.ndarray:
        """Measured PSD on the metric band, (n_channels, n_band)."""
        return self.psd[:, self.grid.band]

    @property
    def position_origin_m(self) -> float:
        """Track position of the first sample, m (0 when unknown)."""
        return 0.0 if self.start_position_m is None else float(self.start_position_m)


def make_record(response: Response, run_index: int, channels: list[str], global_channels: list[str],
                t0_s: float = 0.0, t1_s: float | None = None, role: str = "run", name: str | None = None,
                start_position_m: float | None = None) -> Record:
    """A :class:`Record` of a run (or of its slice ``[t0_s, t1_s)``, seconds)."""
    fs = float(response.sample_rate_hz)
    n = len(response.time)
    i0 = int(round(t0_s * fs))
    i1 = n if t1_s is None else min(n, int(round(t1_s * fs)))
    data = {ch: np.asarray(response.channels[ch][i0:i1], dtype=float) for ch in channels}
    grid = welch_grid(fs, i1 - i0)
    psd = np.array([measured_psd(data[ch], fs) for ch in channels])
    x0 = start_position_m
    if x0 is not None:
        x0 = float(x0) + response.speed * i0 / fs
    return Record(name or response.name, response.name, run_index, float(response.speed_kmh), fs, i0 / fs,
                  list(channels), data, grid, psd, x0, role,
                  np.array([global_channels.index(c) for c in channels], dtype=int))


def slice_name(run: str, t0: float, t1: float) -> str:
    """``run_60kmh.csv[0:20]``."""
    return f"{run}[{t0:g}:{t1:g}]"


def split_roles(measurement: Measurement) -> tuple[list[int], list[int]]:
    """Fit and hold-out runs by speed: sorted distinct speeds alternate fit, hold-out.

    Returns
    -------
    fit, holdout : list of int
        Run indices; empty hold-out for a single run (split in time instead).
    """
    speeds = sorted({round(float(s), 6) for s in measurement.speeds_kmh})
    if len(measurement.runs) == 1:
        return [0], []
    if len(speeds) == 1:
        # several runs at one speed: alternate the runs themselves
        idx = list(range(len(measurement.runs)))
        return idx[0::2], idx[1::2]
    fit_speeds = set(speeds[0::2])
    fit = [i for i, s in enumerate(measurement.speeds_kmh) if round(float(s), 6) in fit_speeds]
    hold = [i for i in range(len(measurement.runs)) if i not in fit]
    return fit, hold


def check_lengths(measurement: Measurement) -> None:
    """Refuse runs too short for the Welch estimate of the diagnosis.

    Raises
    ------
    MeasurementError
        Naming the run, its length and the minimum (10 s per run; 20 s for a single
        run, which is split in two halves).
    """
    single = len(measurement.runs) == 1
    need = 2 * min_duration_s() if single else min_duration_s()
    for r in measurement.runs:
        n = len(r.time)
        fs = r.sample_rate_hz
        dur = n / fs
        if dur < need - 1e-6:
            what = ("a single-run data set is split in two halves of at least "
                    f"{min_duration_s():g} s" if single else "every run needs")
            raise MeasurementError(
                f"{measurement.folder / r.name}: {dur:.3g} s of data is too short for the diagnosis: "
                f"{what} ({MIN_SEGMENTS} Welch segments of {SEGMENT_S:g} s at 50 % overlap); "
                f"at least {need:g} s needed")


def build_records(measurement: Measurement, channels_per_run: list[list[str]],
                  global_channels: list[str]) -> tuple[list[Record], list[Record]]:
    """Whole-run records and the fit / hold-out records of a measurement.

    Returns
    -------
    runs : list of Record
        One per run (role ``run``).
    pieces : list of Record
        The fit and hold-out records (roles ``fit`` / ``holdout``).
    """
    runs = []
    for i, r in enumerate(measurement.runs):
        runs.append(make_record(r, i, channels_per_run[i], global_channels,
                                start_position_m=r.metadata.get("start_position_m")))
    fit, hold = split_roles(measurement)
    pieces = []
    if hold:
        for i in fit:
            pieces.append(_as_role(runs[i], "fit"))
        for i in hold:
            pieces.append(_as_role(runs[i], "holdout"))
    else:
        r = measurement.runs[0]
        total = len(r.time) / r.sample_rate_hz
        half = np.floor(total / 2 * 10) / 10            # a tenth of a second
        x0 = r.metadata.get("start_position_m")
        pieces.append(make_record(r, 0, channels_per_run[0], global_channels, 0.0, half, "fit",
                                  slice_name(r.name, 0.0, half), x0))
        pieces.append(make_record(r, 0, channels_per_run[0], global_channels, half, 2 * half, "holdout",
                                  slice_name(r.name, half, 2 * half), x0))
    return runs, pieces


def _as_role(record: Record, role: str) -> Record:
    from dataclasses import replace

    return replace(record, role=role)


# --------------------------------------------------------------------------------------
# runs at varying speed (the measurement format's column speed_kmh)
# --------------------------------------------------------------------------------------
#: A record is compared with the model at its mean speed when its speed stays within
#: this fraction of that mean (docs/diagnosis-output.md, "Runs at varying speed").
SPEED_TOLERANCE = 0.05


def speed_samples_kmh(response: Response) -> np.ndarray | None:
    """The per-sample speed of a run at varying speed, km/h (None at a constant speed)."""
    v = getattr(response, "speed_samples_kmh", None)
    return None if v is None else np.asarray(v, dtype=float)


def has_varying_speed(measurement: Measurement) -> bool:
    """Whether any run of the data set carries a per-sample speed."""
    return any(speed_samples_kmh(r) is not None for r in measurement.runs)


#: The run's own acceleration is removed from its longitudinal channels below this, Hz.
OWN_ACCELERATION_CUTOFF_HZ = 0.5


def own_acceleration(speed_kmh: np.ndarray, fs: float) -> np.ndarray:
    """The vehicle's own acceleration below the band, m/s^2: ``dv/dt`` of a per-sample
    speed (central differences) low-passed at :data:`OWN_ACCELERATION_CUTOFF_HZ`
    (4th-order Butterworth, zero phase, so that a speed sensor's noise stays out of the
    band)."""
    from scipy import signal

    a = np.gradient(np.asarray(speed_kmh, dtype=float) / 3.6) * fs
    return signal.sosfiltfilt(signal.butter(4, OWN_ACCELERATION_CUTOFF_HZ, fs=fs, output="sos"), a)


def channels_without_own_acceleration(run: Response, channels: list[str]) -> dict[str, np.ndarray]:
    """A run's channels with its own longitudinal acceleration removed below the band.

    A longitudinal accelerometer of a car that changes speed reads the acceleration
    ``dv/dt`` of the whole vehicle (a signal no track model holds); below the band the
    bodies follow it quasi-statically, and its Welch leakage would swamp the band's lowest
    bins. :func:`own_acceleration` is subtracted from every ``*_x`` channel. A run at
    constant speed is returned unchanged.
    """
    v = speed_samples_kmh(run)
    out = {ch: np.asarray(run.channels[ch], dtype=float) for ch in channels}
    if v is None:
        return out
    a = own_acceleration(v, float(run.sample_rate_hz))
    for ch in channels:
        if ch.endswith("_x"):
            out[ch] = out[ch] - a
    return out


def within_tolerance(speed_kmh: np.ndarray, tolerance: float = SPEED_TOLERANCE) -> bool:
    """Whether a speed stays within ``tolerance`` of its mean."""
    m = float(np.mean(speed_kmh))
    return bool(np.max(speed_kmh) <= (1 + tolerance) * m and np.min(speed_kmh) >= (1 - tolerance) * m)


def speed_pieces(speed_kmh: np.ndarray, min_samples: int, tolerance: float = SPEED_TOLERANCE
                 ) -> list[tuple[int, int]]:
    """Consecutive sample ranges of a run, each within ``tolerance`` of its own mean speed.

    Greedy from the start: each piece is the longest stretch from its first sample whose
    speed stays within the tolerance of its own mean. A piece shorter than ``min_samples``
    (the diagnosis uses :func:`min_duration_s`) is grown to that length (its speed then
    leaves the tolerance: a run accelerating faster than ``2 tolerance v / T_min``), a
    last piece shorter than that joins the one before, and a run within the tolerance or
    shorter than two pieces stays whole.

    Parameters
    ----------
    speed_kmh : ndarray, shape (n,)
        Speed at every sample, km/h.
    min_samples : int
        Fewest samples of a piece.

    Returns
    -------
    list of (int, int)
        ``[i0, i1)`` of every piece, covering the run.
    """
    v = np.asarray(speed_kmh, dtype=float)
    n = v.size
    if within_tolerance(v, tolerance) or n < 2 * min_samples:
        return [(0, n)]
    out = []
    i0 = 0
    while i0 < n:
        w = v[i0:]
        mean = np.cumsum(w) / np.arange(1, w.size + 1)
        ok = (np.maximum.accumulate(w) <= (1 + tolerance) * mean) & (np.minimum.accumulate(w) >= (1 - tolerance) * mean)
        length = max(int(np.flatnonzero(ok)[-1]) + 1, min_samples)
        i1 = min(n, i0 + length)
        if i1 - i0 < min_samples and out:
            out[-1] = (out[-1][0], n)
            break
        out.append((i0, i1))
        i0 = i1
    return out


def piece_record(run: Response, run_index: int, i0: int, i1: int, channels: list[str],
                 global_channels: list[str], role: str = "run", name: str | None = None) -> Record:
    """The record of samples ``[i0, i1)`` of a run at varying speed, at its own mean
    speed, named ``run_profile.csv[t0:t1]`` (seconds) unless ``name`` is given; its start
    position is the run's plus the distance travelled to ``i0``, its Welch grid carries its
    speed distribution (:func:`~.spectra.welch_grid`)."""
    from monorail_exu.analysis.spectra import travelled_distance

    fs = float(run.sample_rate_hz)
    v = speed_samples_kmh(run)
    whole = channels_without_own_acceleration(run, channels)
    data = {ch: whole[ch][i0:i1] for ch in channels}
    psd = np.array([measured_psd(data[ch], fs) for ch in channels])
    x0 = run.metadata.get("start_position_m")
    if x0 is not None:
        x0 = float(x0) + (float(travelled_distance(v[:i0 + 1] / 3.6, i0 + 1, fs)[-1]) if i0 > 0 else 0.0)
    if name is None:
        name = slice_name(run.name, round(i0 / fs, 3), round(i1 / fs, 3))
    return Record(name, run.name, run_index, float(np.mean(v[i0:i1])), fs, i0 / fs, list(channels), data,
                  welch_grid(fs, i1 - i0, v[i0:i1]), psd, x0, role,
                  np.array([global_channels.index(c) for c in channels], dtype=int), v[i0:i1].copy())


def build_varying_speed_records(measurement: Measurement, channels_per_run: list[list[str]],
                                global_channels: list[str]) -> tuple[list[Record], list[Record]]:
    """Records of a data set whose runs carry a per-sample speed (see :func:`build_records`).

    A run whose speed stays within :data:`SPEED_TOLERANCE` of its mean is one record at
    its mean speed. A run that leaves it is split into consecutive pieces
    (:func:`speed_pieces`, each at least :func:`min_duration_s` long, the shortest record
    of the diagnosis: with fewer Welch segments the metric's variance correction no
    longer holds), and the pieces take the
    run's place: each is a record at its own mean speed, for the gap map, the fits and
    the hold-out gap. Every such record carries its speed distribution, which smears the
    model's speed-proportional lines as the Welch estimate sees them
    (:func:`~.spectra.speed_ratio_quantiles`). Fit and hold-out roles: by run as
    :func:`split_roles` (a piece has its run's role); a single run split into pieces
    alternates its pieces (the first fitted, the next held out, ...); a single run within
    the tolerance is cut in two halves as at a constant speed. Runs without a speed
    column are recorded as by :func:`build_records`.
    """
    fit, hold = split_roles(measurement)
    per_run = []
    for i, r in enumerate(measurement.runs):
        v = speed_samples_kmh(r)
        x0 = r.metadata.get("start_position_m")
        if v is None:
            per_run.append([make_record(r, i, channels_per_run[i], global_channels, start_position_m=x0)])
            continue
        ranges = speed_pieces(v, int(round(min_duration_s() * r.sample_rate_hz)))
        if len(ranges) == 1:
            per_run.append([piece_record(r, i, 0, len(r.time), channels_per_run[i], global_channels, name=r.name)])
        else:
            per_run.append([piece_record(r, i, a, b, channels_per_run[i], global_channels) for a, b in ranges])
    runs = [rec for recs in per_run for rec in recs]
    if hold:
        pieces = [_as_role(rec, "fit" if rec.run_index in fit else "holdout") for rec in runs]
        return runs, pieces
    if len(per_run[0]) > 1:
        return runs, [_as_role(rec, ("fit", "holdout")[k % 2]) for k, rec in enumerate(runs)]
    r = measurement.runs[0]
    if speed_samples_kmh(r) is None:
        return runs, build_records(measurement, channels_per_run, global_channels)[1]
    fs = r.sample_rate_hz
    half = int(round(np.floor(len(r.time) / fs / 2 * 10) / 10 * fs))
    return runs, [piece_record(r, 0, a, b, channels_per_run[0], global_channels, role,
                               slice_name(r.name, a / fs, b / fs))
                  for a, b, role in ((0, half, "fit"), (half, 2 * half, "holdout"))]
