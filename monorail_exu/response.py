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
    """Acceleration time histories of one run (at one constant speed unless ``metadata`` says otherwise).

    Parameters
    ----------
    time : ndarray, shape (n,)
        Time in s, uniformly sampled.
    channels : dict of str to ndarray
        Acceleration per channel in m/s^2, gravity removed, each of shape (n,).
    speed_kmh : float
        Constant running speed in km/h.
    source : str
        ``"simulation"`` or ``"measurement"`` (informative only: analysis never asks).
    name : str
        Run name, e.g. the CSV file name ``run_60kmh.csv``.
    metadata : dict
        Free-form extras (rolling circumference, start position, ...); a run at varying
        speed has ``speed_kmh``, the speed at each sample (km/h), and ``speed_kmh`` above is
        then its mean.
    """

    time: np.ndarray
    channels: dict[str, np.ndarray]
    speed_kmh: float
    source: str = "simulation"
    name: str = ""
    metadata: dict = field(default_factory=dict)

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
