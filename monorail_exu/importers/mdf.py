"""ASAM MDF recordings (versions 3 and 4), read with asammdf (extra ``loggers``).

A channel is named as in the file; its time is its channel group's master channel, in
s. A name that occurs in more than one channel group is refused as ambiguous.
"""
from __future__ import annotations

import logging
from pathlib import Path

import numpy as np

from monorail_exu.errors import MeasurementError
from monorail_exu.importers.recording import Recording
from monorail_exu.importers.requirements import need

__all__ = ["MdfRecording"]


class MdfRecording(Recording):
    """An MDF 3 or MDF 4 file (``.mdf``, ``.dat``, ``.mf4``)."""

    def __init__(self, path: Path):
        asammdf = need("asammdf", "MDF", path)
        logging.getLogger("asammdf").setLevel(logging.CRITICAL)   # its own errors become ours
        try:
            self._mdf = asammdf.MDF(str(path))
        except Exception as exc:   # asammdf raises many kinds on a damaged file
            raise MeasurementError(f"{path}: not a readable MDF file ({str(exc).splitlines()[0]})") from None
        super().__init__(path, f"MDF {self._mdf.version}")
        masters = set(self._mdf.masters_db.items())
        self._where: dict[str, list[tuple[int, int]]] = {}
        for name, places in self._mdf.channels_db.items():
            data = [(g, i) for g, i in places if (g, i) not in masters]
            if data:
                self._where[name] = data
        self._signals: dict = {}

    def names(self) -> list[str]:
        return list(self._where)

    def _signal(self, name: str):
        if name not in self._signals:
            self._signals[name] = self._read(name)
        return self._signals[name]

    def _read(self, name: str):
        places = self._where[name]
        if len(places) > 1:
            groups = ", ".join(str(g) for g, _ in places)
            raise MeasurementError(
                f"{self.label}: channel {name!r} is in {len(places)} channel groups ({groups}) of this "
                "MDF file: ambiguous"
            )
        group, index = places[0]
        return self._mdf.get(name, group=group, index=index, raw=False)

    def _values(self, name: str) -> np.ndarray:
        return np.asarray(self._signal(name).samples)

    def _own_time(self, name: str) -> np.ndarray | None:
        return np.asarray(self._signal(name).timestamps, dtype=np.float64)

    def unit(self, name: str) -> str | None:
        return self._signal(name).unit or None

    def close(self) -> None:
        self._mdf.close()
