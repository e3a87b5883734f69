"""Measured records of a diagnosis: whole runs, and the fit / hold-out pieces.

A *record* is a run, or a time slice of one, with its Welch PSD per channel. The gap
map and the peak search use the whole runs; the hypotheses are fitted on the FIT
records and judged on the HOLD-OUT records. With two or more speeds the runs are
split by speed (alternate speeds: the lowest is fitted, the next held out, ...); a
single run is cut in time, its first half fitted and its second half held out
(``run_60kmh.csv[0:20]``, seconds).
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
