"""Data loggers' files into measured data sets: ``monorail-exu import SOURCE --map MAP.yaml --out DATASET``.

One module per source format (:mod:`.mdf`, :mod:`.tdms`, :mod:`.hdf5`, :mod:`.mat`,
:mod:`.csv_table`), all opened as a :class:`~.recording.Recording` by
:func:`~.sources.open_recording`; the map (:mod:`.import_map`); the conversion —
units, sign, speed, one uniform time base, offsets, runs — (:mod:`.convert`); and the
whole import (:func:`~.dataset.import_recording`). MDF, TDMS and HDF5 need the
optional extra ``loggers`` (asammdf, npTDMS, h5py).
"""
from __future__ import annotations

from monorail_exu.importers.dataset import import_recording
from monorail_exu.importers.import_map import IMPORT_MAP_FORMAT, ImportMap, load_import_map

__all__ = ["IMPORT_MAP_FORMAT", "ImportMap", "import_recording", "load_import_map"]
