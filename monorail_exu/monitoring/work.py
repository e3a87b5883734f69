"""The unit of work of the fleet monitor: one recording read and analysed, from plain data.

:func:`analyse_recording` is the worker function every executor of
:mod:`monorail_exu.studies.executors` runs (module level, plain picklable arguments,
so that it is sent by reference to a Dask cluster). It reads the recording, splits a
train's data set per car (:func:`~monorail_exu.monitoring.cars.split_cars`) and
estimates each car's runouts (:func:`~monorail_exu.monitoring.estimate.estimate_runouts`).
Its result is small and plain (a few numbers per car), cached by the recording's
content key.
"""
from __future__ import annotations

import logging
import time

from monorail_exu.errors import MonorailError

log = logging.getLogger(__name__)


def analyse_recording(folder: str, car: int | None) -> dict:
    """One recording's result: per car the runouts, or why it is skipped.

    Parameters
    ----------
    folder : str
        The recording's folder.
    car : int or None
        The manifest's ``car`` (None for a data set with ``car<k>_`` channels).

    Returns
    -------
    dict
        ``{"skipped": reason}`` where the reader refuses the data set (its one-line
        message); else ``{"cars": {"<k>": result}}``, each result that of
        :func:`~monorail_exu.monitoring.estimate.estimate_runouts` or, where the
        analysis refuses the car's data (too short, speeds outside the vehicle's range),
        ``{"error": reason}``; and ``wall_s``.
    """
    from monorail_exu.files.measurement import read_measurement
    from monorail_exu.monitoring.cars import split_cars
    from monorail_exu.monitoring.estimate import estimate_runouts

    t0 = time.perf_counter()
    here = str(folder).rstrip("/") + "/"

    def line(exc: Exception) -> str:
        text = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        return text.replace(here, "")      # names the files relative to the recording

    try:
        measurement = read_measurement(folder)
        cars = split_cars(measurement, car)
    except MonorailError as exc:
        return {"skipped": line(exc)}
    out = {}
    for k, one in cars:
        try:
            out[str(k)] = estimate_runouts(one)
        except MonorailError as exc:
            out[str(k)] = {"error": line(exc)}
        log.info("%s car %d analysed", folder, k)
    return {"cars": out, "wall_s": time.perf_counter() - t0}
