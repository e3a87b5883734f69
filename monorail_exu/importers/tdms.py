"""NI TDMS recordings, read with npTDMS (extra ``loggers``).

A channel is named ``group/channel``, or just ``channel`` where no other group has a
channel of that name. Its time is the waveform time of its properties
(``wf_increment``, ``wf_start_offset``, in s), else a channel named ``time`` or ``t``
of the same group with as many samples, else the one the import map names.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from monorail_exu.errors import MeasurementError
from monorail_exu.importers.recording import Recording
from monorail_exu.importers.requirements import need

__all__ = ["TdmsRecording"]


class TdmsRecording(Recording):
    """A TDMS file (``.tdms``)."""

    def __init__(self, path: Path):
        nptdms = need("nptdms", "TDMS", path)
        try:
            self._file = nptdms.TdmsFile.read(str(path))
        except Exception as exc:   # npTDMS raises many kinds on a damaged file
            raise MeasurementError(f"{path}: not a readable TDMS file ({str(exc).splitlines()[0]})") from None
        super().__init__(path, "TDMS")
        self._channels: dict[str, object] = {}
        self._group_of: dict[str, str] = {}
        count: dict[str, int] = {}
        for group in self._file.groups():
            for channel in group.channels():
                count[channel.name] = count.get(channel.name, 0) + 1
        for group in self._file.groups():
            for channel in group.channels():
                full = f"{group.name}/{channel.name}"
                self._channels[full] = channel
                self._group_of[full] = group.name
                if count[channel.name] == 1:
                    self._channels[channel.name] = channel
                    self._group_of[channel.name] = group.name

    def names(self) -> list[str]:
        return list(self._channels)

    def _values(self, name: str) -> np.ndarray:
        return np.asarray(self._channels[name][:])

    def _own_time(self, name: str) -> np.ndarray | None:
        channel = self._channels[name]
        if "wf_increment" not in channel.properties:
            return None
        return np.asarray(channel.time_track(), dtype=np.float64)

    def _siblings(self, name: str) -> list[str]:
        group = self._group_of[name]
        return [n for n in self._channels if "/" in n and self._group_of[n] == group]

    def unit(self, name: str) -> str | None:
        return self._channels[name].properties.get("unit_string") or None
