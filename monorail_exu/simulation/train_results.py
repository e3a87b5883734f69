"""A train's own results: the coupler forces over the record and the car with the worst vertical ride.

``runs[<file>]["train"]`` of ``metrics.json`` (:func:`train_metrics`) and the couplers' columns of the
forces table (:func:`coupler_columns`).
"""
from __future__ import annotations

import numpy as np

from monorail_exu.simulation.metrics import unprefixed


def coupler_tension(force: np.ndarray) -> np.ndarray:
    """The coupler's force along the train, N, positive in tension (draft), from Exudyn's connector force
    k e + c e' (global axes, e the rear car's end less the front car's: negative x when the cars pull
    apart), shape (n,)."""
    return -np.asarray(force)[:, 0]


def _record(time: np.ndarray, t_start: float, duration: float) -> np.ndarray:
    return (time >= t_start - 1e-9) & (time < t_start + duration - 1e-9)


def coupler_metrics(time: np.ndarray, couplers: dict, t_start: float, duration: float) -> list[dict]:
    """Per coupler over the record: ``between`` [k, k + 1], ``longitudinal_max_n`` (largest |force| along
    the train), ``longitudinal_mean_n`` (its mean, positive in tension), ``lateral_max_n`` and
    ``vertical_max_n`` (largest |force| across and up), N.

    Parameters
    ----------
    time : ndarray, shape (n,)
        Solver time of the force samples, s.
    couplers : dict
        (k, k + 1) -> (n, 3) connector force, N (:attr:`~monorail_exu.model.solver.Solution.coupler_force`).
    t_start, duration : float
        The record's start and length, s.
    """
    out = []
    for (k, k1), force in sorted(couplers.items()):
        n = min(len(time), len(force))
        f = np.asarray(force)[:n][_record(time[:n], t_start, duration)]
        tension = coupler_tension(f)
        out.append({"between": [int(k), int(k1)],
                    "longitudinal_max_n": round(float(np.max(np.abs(tension))), 3),
                    "longitudinal_mean_n": round(float(np.mean(tension)), 3),
                    "lateral_max_n": round(float(np.max(np.abs(f[:, 1]))), 3),
                    "vertical_max_n": round(float(np.max(np.abs(f[:, 2]))), 3)})
    return out


def carbody_vertical_sperling(channels: dict, cars: int) -> dict[int, float]:
    """Each car's highest car-body vertical Sperling index among its ``car<k>_carbody_*_z`` channels
    (``channels``: per-channel metrics of :func:`~monorail_exu.simulation.metrics.run_metrics`)."""
    out = {}
    for k in range(1, cars + 1):
        values = [m["sperling"] for name, m in channels.items() if name.startswith(f"car{k}_")
                  and unprefixed(name).startswith("carbody_") and name.endswith("_z") and "sperling" in m]
        if values:
            out[k] = float(max(values))
    return out


def train_metrics(couplers: list[dict], channels: dict, cars: int) -> dict:
    """``runs[<file>]["train"]`` of ``metrics.json``: ``cars``, ``couplers`` (:func:`coupler_metrics`),
    ``carbody_vertical_sperling`` (car -> its highest car-body vertical Sperling index,
    :func:`carbody_vertical_sperling`) and ``worst_car``, the car (1-based) with the highest of them."""
    sperling = carbody_vertical_sperling(channels, cars)
    return {"cars": cars, "couplers": couplers,
            "carbody_vertical_sperling": {str(k): round(v, 6) for k, v in sperling.items()},
            "worst_car": max(sperling, key=sperling.get) if sperling else None}


def coupler_columns(time: np.ndarray, couplers: dict, t_out: np.ndarray) -> dict:
    """The forces table's columns of the couplers on the output grid ``t_out`` (s): ``coupler_<k>_<k+1>_fx``
    (along the train, positive in tension), ``_fy`` and ``_fz`` (Exudyn's global y and z components), N."""
    out = {}
    for (k, k1), force in sorted(couplers.items()):
        n = min(len(time), len(force))
        f = np.asarray(force)[:n]
        out[f"coupler_{k}_{k1}_fx"] = np.interp(t_out, time[:n], coupler_tension(f))
        out[f"coupler_{k}_{k1}_fy"] = np.interp(t_out, time[:n], f[:, 1])
        out[f"coupler_{k}_{k1}_fz"] = np.interp(t_out, time[:n], f[:, 2])
    return out


def car_channels(channels: dict, k: int) -> dict:
    """Car k's entries of a train's channel dict (accelerations or their metrics), without the ``car<k>_``
    prefix: what one car of its own would have."""
    prefix = f"car{k}_"
    return {name.removeprefix(prefix): value for name, value in channels.items() if name.startswith(prefix)}


def car_response(response, k: int):
    """Car k of a train's run as a one-car :class:`~monorail_exu.response.Response` (its channels unprefixed)."""
    from dataclasses import replace

    return replace(response, channels=car_channels(response.channels, k))


def car_case_metrics(metrics: dict, k: int) -> dict:
    """Car k's share of a train's ``metrics.json`` content, as a one-car case's: every run's ``channels`` and
    ``en12299_nmv`` of that car, unprefixed."""
    runs = {name: {**run, "channels": car_channels(run["channels"], k),
                   "en12299_nmv": car_channels(run.get("en12299_nmv", {}), k)}
            for name, run in metrics["runs"].items()}
    return {**metrics, "case": f"{metrics.get('case', '')}, car {k}", "runs": runs}


def figure_cars(metrics: dict) -> list[int]:
    """The cars of a train whose figures a run writes: every run's worst car (car 1 where none is known)."""
    worst = {run["train"]["worst_car"] for run in metrics["runs"].values() if run.get("train", {}).get("worst_car")}
    return sorted(worst) or [1]
