"""The runout of each bogie's driving tyres in one car's recording: the diagnosis's wheel fit.

Nothing here is a second estimator. The records (runs at varying speed cut into pieces
of nearly constant speed, each with its Welch PSD and the model's transfer at its own
speed), the baseline model, the nuisances (the track's roughness scale and the sensor
noise floors, fitted per recording: every trip runs on another stretch) and the wheel
fit are those of :func:`~monorail_exu.diagnosis.diagnose` and its ``wheel_oor`` /
``wheel_polygon`` fits (:func:`~monorail_exu.diagnosis.effects.wheel.fit_wheel_order`:
rolling circumference scanned both bogies together and then bogie by bogie, coherent
complex pattern amplitudes), on the diagnosis's own fit records: the number is the one
``diagnose`` reports for ``wheel_oor`` on the same data set.

Per bogie and order 1, 2, 3 the result is the **in-phase equivalent** runout
``|sum_j e_j exp(i phi_j)| / n`` (mm, ``docs/diagnosis-output.md``). An order whose line
lies above the analysed band at the recording's speeds has no value (None); a bogie
without a channel above it (``bogie_<b>_z`` or ``carbody_<b>_z``) has none either, with
the reason.
"""
from __future__ import annotations

import logging
import warnings

import numpy as np

from monorail_exu.diagnosis.expected.lines import BOGIES, LINE_F_MAX_HZ
from monorail_exu.files.measurement import Measurement

log = logging.getLogger(__name__)

#: The orders reported.
ORDERS = (1, 2, 3)


def bogie_channels(channels: list[str], bogie: str) -> list[str]:
    """The vertical channels right above or on a bogie that the fit uses."""
    return [c for c in channels if c in (f"bogie_{bogie}_z", f"carbody_{bogie}_z")]


def estimate_runouts(measurement: Measurement, orders=ORDERS, baseline=None) -> dict:
    """In-phase equivalent runout per bogie and order of one car's data set.

    Parameters
    ----------
    measurement : Measurement
        One car's data set (no ``car<k>_`` prefixes: :func:`~monorail_exu.monitoring.cars.split_cars`).
    orders : sequence of int
        Out-of-round orders to fit (default 1, 2, 3).
    baseline : Case, path or None
        As :func:`~monorail_exu.diagnosis.diagnose` takes it (default the manifest's vehicle
        over the modified FRA class-6 track).

    Returns
    -------
    dict
        ``bogies``: per bogie ``{"orders_mm": {"1": x, "2": x, "3": x}, "note": str or None}``
        (mm, None where not estimable); ``speed_kmh``: ``[min, max]`` of the runs' speeds, km/h;
        ``track_scale``: the fitted roughness scale; ``records``: how many records were fitted;
        ``notes``: the diagnosis's warnings (pieces left out, channels the model lacks).

    Raises
    ------
    MeasurementError, CaseError
        What the diagnosis refuses (too short for the Welch estimate, speeds outside the
        vehicle's range, no usable channel).
    """
    from monorail_exu.diagnosis.diagnose import locate, prepare
    from monorail_exu.diagnosis.effects.fitting import Context
    from monorail_exu.diagnosis.effects.wheel import fit_wheel_order

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        s = prepare(measurement, baseline)
    nuisance, exclusions, _detection, scale_extra, _models, _peaks = locate(s)
    records = s.fit_records
    ctx = Context(s.bank, records, s.holdout_records, s.runs, nuisance, exclusions, None, s.circumference,
                  scale_extra=scale_extra)
    speeds = np.concatenate([np.atleast_1d(r.speed_samples_kmh if r.speed_samples_kmh is not None else r.speed_kmh)
                             for r in measurement.runs])
    c_min = min(s.circumference.values()) * 0.97
    values: dict[str, dict[str, float | None]] = {b: {} for b in BOGIES}
    for n in orders:
        if n * min(r.speed for r in records) / c_min > LINE_F_MAX_HZ:
            for b in BOGIES:
                values[b][str(n)] = None
            continue
        fit = fit_wheel_order(ctx, int(n))
        for b in BOGIES:
            values[b][str(n)] = round(float(fit.detail["equivalent_mm"][b]), 4)
    out = {}
    for b in BOGIES:
        seen = bogie_channels(s.channels, b)
        if not seen:
            out[b] = {"orders_mm": None,
                      "note": f"no channel above the {b} bogie (bogie_{b}_z or carbody_{b}_z): its runout "
                              f"cannot be told from the other bogie's"}
        else:
            out[b] = {"orders_mm": values[b], "note": None}
    return {"bogies": out, "speed_kmh": [round(float(np.min(speeds)), 2), round(float(np.max(speeds)), 2)],
            "track_scale": round(float(nuisance.track_scale), 4), "records": len(records), "notes": list(s.notes)}
