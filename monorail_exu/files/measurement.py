"""Measured data sets, format ``monorail-measurement/1``: the public entry points.

A measured data set is a folder holding ``manifest.yaml`` and one CSV file per
run (at one constant speed, or at the varying speed of its column ``speed_kmh``); the
format is specified in
``docs/measurement-format.md``.

- :func:`read_measurement` (:mod:`~monorail_exu.files.measurement_reader`) enforces
  every rejection rule of that document and raises
  :class:`~monorail_exu.errors.MeasurementError` with a one-line message naming the
  file and the line, column or key concerned;
- :func:`write_measurement` (:mod:`~monorail_exu.files.measurement_writer`) writes a
  data set that :func:`read_measurement` reads back to the same
  :class:`~monorail_exu.response.Response` data;
- :class:`Measurement` and the format's limits live in
  :mod:`~monorail_exu.files.measurement_format`.
"""
from __future__ import annotations

from monorail_exu.files.measurement_format import (
    MANIFEST_NAME,
    MAX_JITTER,
    MEASUREMENT_FORMAT,
    MIN_DURATION_S,
    MIN_SAMPLE_RATE_HZ,
    Measurement,
)
from monorail_exu.files.measurement_reader import read_measurement
from monorail_exu.files.measurement_writer import write_measurement

__all__ = [
    "MEASUREMENT_FORMAT",
    "MANIFEST_NAME",
    "MIN_DURATION_S",
    "MIN_SAMPLE_RATE_HZ",
    "MAX_JITTER",
    "Measurement",
    "read_measurement",
    "write_measurement",
]
