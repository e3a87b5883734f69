"""HDF5 recordings, read with h5py (extra ``loggers``); MATLAB v7.3 files are HDF5 too.

A signal is a numeric dataset of one vector, named by its path without the leading
``/`` (``acc/AccZ_Front``). Its time comes from its attributes where it has them — a
step ``wf_increment`` or ``dt`` (s) or a rate ``sample_rate_hz``, ``sample_rate`` or
``fs`` (Hz), starting at ``wf_start_offset``, ``t0`` or ``start_time`` (s, default 0)
— else from a dataset named ``time`` or ``t`` in the same group with as many samples,
else from the one the import map names. A unit attribute (``unit``, ``units``,
``unit_string``) is read as the declared unit.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from monorail_exu.errors import MeasurementError
from monorail_exu.importers.recording import Recording
from monorail_exu.importers.requirements import need

__all__ = ["Hdf5Recording"]

_STEP_ATTRS = ("wf_increment", "dt")
_RATE_ATTRS = ("sample_rate_hz", "sample_rate", "fs")
_START_ATTRS = ("wf_start_offset", "t0", "start_time")
_UNIT_ATTRS = ("unit", "units", "unit_string")
_MATLAB_INTERNAL = ("#refs#", "#subsystem#")


def _text(value) -> str:
    if isinstance(value, bytes):
        return value.decode("utf-8", "replace")
    if isinstance(value, np.ndarray) and value.size == 1:
        return _text(value.reshape(-1)[0])
    return str(value)


def _number(value) -> float:
    return float(np.asarray(value).reshape(-1)[0])


class Hdf5Recording(Recording):
    """An HDF5 file (``.h5``, ``.hdf5``), or a MATLAB v7.3 ``.mat`` file (``kind``)."""

    def __init__(self, path: Path, kind: str = "HDF5"):
        h5py = need("h5py", kind, path)
        try:
            self._file = h5py.File(str(path), "r")
        except OSError as exc:
            raise MeasurementError(f"{path}: not a readable {kind} file ({str(exc).splitlines()[0]})") from None
        super().__init__(path, kind)
        self._datasets: dict[str, object] = {}

        def visit(name, obj):
            if isinstance(obj, h5py.Dataset) and not name.startswith(_MATLAB_INTERNAL):
                if obj.dtype.kind in "iuf" and obj.ndim >= 1 and max(obj.shape) == obj.size:
                    self._datasets[name] = obj

        self._file.visititems(visit)

    def names(self) -> list[str]:
        return list(self._datasets)

    def _values(self, name: str) -> np.ndarray:
        return np.asarray(self._datasets[name][()]).reshape(-1)

    def _own_time(self, name: str) -> np.ndarray | None:
        attrs = self._datasets[name].attrs
        n = self._datasets[name].size
        step = next((_number(attrs[a]) for a in _STEP_ATTRS if a in attrs), None)
        if step is None:
            rate = next((_number(attrs[a]) for a in _RATE_ATTRS if a in attrs), None)
            if rate is None:
                return None
            if not rate > 0.0:
                raise MeasurementError(f"{self.label}: channel {name!r}: sample rate {rate!r} Hz, must be > 0")
            step = 1.0 / rate
        start = next((_number(attrs[a]) for a in _START_ATTRS if a in attrs), 0.0)
        return start + step * np.arange(n)

    def _siblings(self, name: str) -> list[str]:
        group = name.rsplit("/", 1)[0] if "/" in name else ""
        return [n for n in self._datasets if (n.rsplit("/", 1)[0] if "/" in n else "") == group]

    def unit(self, name: str) -> str | None:
        attrs = self._datasets[name].attrs
        return next((_text(attrs[a]) for a in _UNIT_ATTRS if a in attrs), None)

    def close(self) -> None:
        self._file.close()
