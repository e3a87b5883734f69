"""The one data type every analysis consumes: a recorded run.

Simulated and measured runs are both a :class:`Response`; channels are
accelerations in m/s^2 named ``<body>_<place>_<axis>`` (``carbody_front_z``,
``bogie_rear_y``, ...), see ``docs/measurement-format.md``.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field

import numpy as np

CHANNEL_PATTERN = re.compile(r"^(carbody|bogie)_(front|rear|centre)_(x|y|z)$")


def is_channel_name(name: str) -> bool:
    """Return True if ``name`` follows ``<body>_<place>_<axis>``."""
    return CHANNEL_PATTERN.match(name) is not None


@dataclass
class Response:
    """Acceleration time histories of one run, at one constant speed or at a speed that varies.

    Parameters
    ----------
    time : ndarray, shape (n,)
        Time in s, uniformly sampled.
    channels : dict of str to ndarray
        Acceleration per channel in m/s^2, gravity removed, each of shape (n,).
    speed_kmh : float
        Running speed in km/h: the constant speed, or the mean speed of a run at
        varying speed (the mean of ``speed_samples_kmh``).
    source : str
        ``"simulation"`` or ``"measurement"`` (informative only: analysis never asks).
    name : str
        Run name, e.g. the CSV file name ``run_60kmh.csv``.
    metadata : dict
        Free-form extras (rolling circumference, start position, ...).
    speed_samples_kmh : ndarray, shape (n,), optional
        Running speed at every sample in km/h (> 0) for a run at varying speed (the
        measurement format's column ``speed_kmh``); None for a run at the constant
        ``speed_kmh``.
    """

    time: np.ndarray
    channels: dict[str, np.ndarray]
    speed_kmh: float
    source: str = "simulation"
    name: str = ""
    metadata: dict = field(default_factory=dict)
    speed_samples_kmh: np.ndarray | None = None

    @property
    def varying_speed(self) -> bool:
        """True for a run that carries a per-sample speed."""
        return self.speed_samples_kmh is not None

    @property
    def mean_speed_kmh(self) -> float:
        """Mean running speed in km/h (the constant speed of a constant-speed run)."""
        if self.speed_samples_kmh is None:
            return float(self.speed_kmh)
        return float(np.mean(self.speed_samples_kmh))

    @property
    def speed_series_kmh(self) -> np.ndarray:
        """Running speed at every sample in km/h, shape (n,) (constant for a constant-speed run)."""
        if self.speed_samples_kmh is None:
            return np.full(len(self.time), float(self.speed_kmh))
        return np.asarray(self.speed_samples_kmh, dtype=np.float64)

    @property
    def speed(self) -> float:
        """Speed in m/s."""
        return self.speed_kmh / 3.6

    @property
    def sample_rate_hz(self) -> float:
        """Sampling rate in Hz from the mean time step."""
        return (len(self.time) - 1) / (self.time[-1] - self.time[0])

    @property
    def duration_s(self) -> float:
        """Record length in s (n samples times the time step)."""
        return len(self.time) / self.sample_rate_hz

    def __getitem__(self, channel: str) -> np.ndarray:
        return self.channels[channel]
