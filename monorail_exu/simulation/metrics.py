"""Per-run metrics: what ``metrics.json`` records for each run and channel."""
from __future__ import annotations

import numpy as np

from monorail_exu.analysis.comfort import en12299_mean_comfort, iso2631_weighted_rms
from monorail_exu.analysis.spectra import amplitude_spectrum, dominant_peak
from monorail_exu.analysis.sperling import sperling_grade, sperling_index, sperling_line_share
from monorail_exu.files.measurement_format import car_channel
from monorail_exu.response import Response

#: Band in which the dominant frequency of a channel is sought, Hz.
DOMINANT_BAND_HZ = (0.5, 40.0)

#: Orders n of the out-of-round lines n v / C counted by ``sperling_line_share``.
LINE_SHARE_ORDERS = (1, 2, 3)
#: Half width of the band around each out-of-round line counted by ``sperling_line_share``, Hz.
LINE_SHARE_HALF_WIDTH_HZ = 0.3


def channel_metrics(acc: np.ndarray, fs: float, channel: str) -> dict:
    """RMS (m/s^2), dominant frequency (Hz) and its amplitude (m/s^2) of one channel;
    for car-body channels also the ISO 2631-1 weighted RMS (m/s^2; Wk vertical, Wd
    horizontal), and for car-body z and y channels the Sperling index (GB 5599, 5 s
    segments, spectral method) and its grade.
    """
    acc = np.asarray(acc, dtype=float)
    f, a = amplitude_spectrum(acc, fs, window="hann")
    fmax = min(DOMINANT_BAND_HZ[1], fs / 2 * 0.9)
    f_dom, a_dom = dominant_peak(f, a, fmin=DOMINANT_BAND_HZ[0], fmax=fmax)
    out = {"rms": float(np.sqrt(np.mean((acc - acc.mean()) ** 2))),
           "dominant_frequency_hz": float(f_dom), "dominant_amplitude": float(a_dom)}
    body, _, axis = unprefixed(channel).split("_")
    if body == "carbody":
        out["iso2631_weighted_rms"] = iso2631_weighted_rms(acc, fs, axis=axis)
    if body == "carbody" and axis in ("y", "z"):
        direction = "vertical" if axis == "z" else "lateral"
        w = sperling_index(acc, fs, direction=direction, segment_s=5.0, fmax=min(40.0, fs / 2))
        out["sperling"] = float(w)
        out["sperling_grade"] = sperling_grade(w)
    return out


def unprefixed(channel: str) -> str:
    """A channel's name without a train's ``car<k>_`` prefix (``car3_bogie_front_z`` -> ``bogie_front_z``)."""
    parsed = car_channel(channel)
    return channel if parsed is None else parsed[1]


def car_prefixes(names) -> list[str]:
    """The ``car<k>_`` prefixes among channel names, in car order; ``[""]`` for one car's channels."""
    cars = sorted({parsed[0] for parsed in map(car_channel, names) if parsed is not None and parsed[0] is not None})
    return [f"car{k}_" for k in cars] or [""]


def run_metrics(response: Response) -> dict:
    """Metrics of every channel of a run, plus EN 12299 N_MV per car-body place (of each car of a train:
    ``car<k>_carbody_<place>``)."""
    fs = response.sample_rate_hz
    channels = {name: channel_metrics(x, fs, name) for name, x in sorted(response.channels.items())}
    comfort = {}
    for prefix in car_prefixes(response.channels):
        for place in ("front", "centre", "rear"):
            az = response.channels.get(f"{prefix}carbody_{place}_z")
            if az is None:
                continue
            ax = response.channels.get(f"{prefix}carbody_{place}_x")
            ay = response.channels.get(f"{prefix}carbody_{place}_y")
            comfort[f"{prefix}carbody_{place}"] = float(en12299_mean_comfort(ax, ay, az, fs))
    return {"channels": channels, "en12299_nmv": comfort}


#: Channels summarised in study tables, and the metrics per channel.
STUDY_CHANNELS = ("carbody_front_z", "carbody_centre_z", "carbody_rear_z", "bogie_front_z", "bogie_rear_z",
                  "carbody_front_y", "carbody_rear_y")


def oor_frequency_hz(speed_kmh: float, rolling_circumference_m: float, order: int = 1) -> float:
    """Wheel out-of-round frequency n v / C, Hz."""
    return order * speed_kmh / 3.6 / rolling_circumference_m


def flat_metrics(response: Response, rolling_circumference_m: float) -> dict:
    """One flat row of metrics of a run (the columns of ``study.csv``).

    Keys: ``rolling_circumference_m``, ``oor_frequency_hz`` (v / C), and per channel
    of :data:`STUDY_CHANNELS` present: ``<channel>.rms`` (m/s^2),
    ``<channel>.oor_amplitude`` (m/s^2, the line at v / C), and for car-body
    channels ``<channel>.sperling`` (GB 5599, 5 s segments; vertical for z, lateral
    for y). The linear frequency-domain path returns the same keys. A train's run has them for every
    car, ``car<k>_<channel>.<metric>``.
    """
    from monorail_exu.analysis.lines import line_amplitude

    fs = response.sample_rate_hz
    f_oor = oor_frequency_hz(response.speed_kmh, rolling_circumference_m)
    row = {"rolling_circumference_m": rolling_circumference_m, "oor_frequency_hz": f_oor}
    names = [prefix + name for prefix in car_prefixes(response.channels) for name in STUDY_CHANNELS]
    for name in names:
        if name not in response.channels:
            continue
        x = np.asarray(response.channels[name])
        row[f"{name}.rms"] = float(np.sqrt(np.mean((x - x.mean()) ** 2)))
        row[f"{name}.oor_amplitude"] = line_amplitude(x, fs, f_oor)
        if unprefixed(name).startswith("carbody_"):
            direction = "vertical" if name.endswith("_z") else "lateral"
            row[f"{name}.sperling"] = float(sperling_index(x, fs, direction=direction, segment_s=5.0,
                                                           fmax=min(40.0, fs / 2)))
    return row


def oor_line_frequencies_hz(speed_kmh: float, rolling_circumference_m: float) -> list[float]:
    """The out-of-round lines ``n v / C`` of :data:`LINE_SHARE_ORDERS`, Hz."""
    return [oor_frequency_hz(speed_kmh, rolling_circumference_m, n) for n in LINE_SHARE_ORDERS]


def line_share_by_channel(response: Response, rolling_circumference_m: float) -> dict:
    """``sperling_line_share`` of every car-body vertical channel of a run.

    The share of the GB 5599 spectral Sperling sum (5 s segments, the estimator of the
    ``sperling`` metric) within :data:`LINE_SHARE_HALF_WIDTH_HZ` of the out-of-round
    lines ``n v / C`` (n in :data:`LINE_SHARE_ORDERS`, C the mean rolling circumference);
    see :func:`monorail_exu.analysis.sperling.sperling_line_share`.

    Returns
    -------
    dict
        ``carbody_<place>_z`` (a train's ``car<k>_carbody_<place>_z``) -> share in [0, 1].
    """
    fs = response.sample_rate_hz
    lines = oor_line_frequencies_hz(response.speed_kmh, rolling_circumference_m)
    return {name: sperling_line_share(x, fs, lines, LINE_SHARE_HALF_WIDTH_HZ, direction="vertical",
                                      segment_s=5.0, fmax=min(40.0, fs / 2))
            for name, x in sorted(response.channels.items())
            if unprefixed(name).startswith("carbody_") and name.endswith("_z")}
