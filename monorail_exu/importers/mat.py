"""MATLAB ``.mat`` recordings: versions 4 and 5 (v6, v7) with scipy.io; v7.3 is HDF5.

scipy.io cannot read v7.3 files (it says so and points to HDF5); they are HDF5 files
with a 512-byte MATLAB header, so they are read with :mod:`~monorail_exu.importers.hdf5`
(extra ``loggers``). A signal is a top-level numeric variable holding one vector;
its time is a variable named ``time`` or ``t`` with as many samples, or the one the
import map names. Structs and cell arrays are not read.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from monorail_exu.errors import MeasurementError
from monorail_exu.importers.recording import Recording

__all__ = ["MatRecording", "is_mat73", "open_mat"]

_MAT73_MARK = b"MATLAB 7.3 MAT-file"


def is_mat73(head: bytes) -> bool:
    """True for the header of a MATLAB v7.3 (HDF5) file."""
    return head.startswith(_MAT73_MARK)


class MatRecording(Recording):
    """A MATLAB v4 or v5 (v6, v7) file."""

    def __init__(self, path: Path):
        import scipy.io

        try:
            version = scipy.io.matlab.matfile_version(str(path))[0]
            data = scipy.io.loadmat(str(path), squeeze_me=False, struct_as_record=True)
        except Exception as exc:   # scipy raises many kinds on a damaged file
            raise MeasurementError(f"{path}: not a readable MATLAB file ({str(exc).splitlines()[0]})") from None
        super().__init__(path, f"MATLAB v{'4' if version == 0 else '5'}")
        self._variables = {
            k: v for k, v in data.items()
            if not k.startswith("__") and isinstance(v, np.ndarray) and v.dtype.kind in "iuf"
            and v.size > 0 and max(v.shape) == v.size
        }

    def names(self) -> list[str]:
        return list(self._variables)

    def _values(self, name: str) -> np.ndarray:
        return self._variables[name].reshape(-1)


def open_mat(path: Path, head: bytes) -> Recording:
    """Open a ``.mat`` file of any version."""
    if is_mat73(head):
        from monorail_exu.importers.hdf5 import Hdf5Recording

        return Hdf5Recording(path, kind="MATLAB v7.3 (HDF5)")
    return MatRecording(path)
