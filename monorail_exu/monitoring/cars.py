"""A measured data set split per car: one single-car data set for each ``car<k>_`` prefix.

The measurement format's "Trains" section lets one run file hold several cars' channels,
each prefixed ``car<k>_`` (k = 1 the leading car). The fleet monitor analyses each car
on its own: :func:`split_cars` makes, for each prefix found, a
:class:`~monorail_exu.files.measurement.Measurement` holding that car's channels under
their plain names (the car's ``vehicle`` from the manifest's ``cars`` list where it
gives one). A data set without prefixes is the manifest's ``car``.
"""
from __future__ import annotations

from dataclasses import replace

from monorail_exu.errors import MeasurementError
from monorail_exu.files.measurement import Measurement
from monorail_exu.files.measurement_format import car_channel
from monorail_exu.response import Response


def car_numbers(measurement: Measurement) -> list[int]:
    """The cars whose channels carry a ``car<k>_`` prefix in any run, sorted
    (:func:`~monorail_exu.files.measurement_format.car_channel`)."""
    return sorted({parsed[0] for run in measurement.runs for parsed in map(car_channel, run.channels)
                   if parsed is not None and parsed[0] is not None})


def split_cars(measurement: Measurement, car: int | None = None) -> list[tuple[int, Measurement]]:
    """``(car, single-car data set)`` for every car of a data set.

    Parameters
    ----------
    measurement : Measurement
        As read by :func:`~monorail_exu.files.measurement.read_measurement`.
    car : int, optional
        The instrumented car of a data set without prefixes (the manifest's ``car``).

    Raises
    ------
    MeasurementError
        A data set without prefixes and without ``car``.
    """
    cars = car_numbers(measurement)
    if not cars:
        if car is None:
            raise MeasurementError("manifest.yaml: car: missing (no car<k>_ channels either)")
        return [(int(car), measurement)]
    vehicles = (measurement.manifest or {}).get("cars")
    out = []
    for k in cars:
        runs = []
        for run in measurement.runs:
            channels = {parsed[1]: x for name, x in run.channels.items()
                        if (parsed := car_channel(name)) is not None and parsed[0] == k}
            runs.append(Response(run.time, channels, run.speed_kmh, source=run.source, name=run.name,
                                 metadata=dict(run.metadata), speed_samples_kmh=run.speed_samples_kmh))
        vehicle = measurement.vehicle
        if isinstance(vehicles, list) and len(vehicles) >= k:
            entry = vehicles[k - 1]
            vehicle = entry.get("vehicle", vehicle) if isinstance(entry, dict) else (entry or vehicle)
        out.append((k, replace(measurement, runs=runs, vehicle=vehicle, train_cars=None, car=k)))
    return out
