"""Per-run metrics: what ``metrics.json`` records for each run and channel."""
from __future__ import annotations

import numpy as np

from .analysis.comfort import en12299_mean_comfort
from .analysis.spectra import amplitude_spectrum, dominant_peak
from .analysis.sperling import sperling_grade, sperling_index
from .response import Response

#: Band in which the dominant frequency of a channel is sought, Hz.
DOMINANT_BAND_HZ = (0.5, 40.0)


def channel_metrics(acc: np.ndarray, fs: float, channel: str) -> dict:
    """RMS (m/s^2), dominant frequency (Hz) and its amplitude (m/s^2) of one channel;
    for car-body z and y channels also the Sperling index (GB 5599, 5 s segments,
    spectral method) and its grade.
    """
    acc = np.asarray(acc, dtype=float)
    f, a = amplitude_spectrum(acc, fs, window="hann")
    fmax = min(DOMINANT_BAND_HZ[1], fs / 2 * 0.9)
    f_dom, a_dom = dominant_peak(f, a, fmin=DOMINANT_BAND_HZ[0], fmax=fmax)
    out = {"rms": float(np.sqrt(np.mean((acc - acc.mean()) ** 2))),
           "dominant_frequency_hz": float(f_dom), "dominant_amplitude": float(a_dom)}
    body, _, axis = channel.split("_")
    if body == "carbody" and axis in ("y", "z"):
        direction = "vertical" if axis == "z" else "lateral"
        w = sperling_index(acc, fs, direction=direction, segment_s=5.0, fmax=min(40.0, fs / 2))
        out["sperling"] = float(w)
        out["sperling_grade"] = sperling_grade(w)
    return out


def run_metrics(response: Response) -> dict:
    """Metrics of every channel of a run, plus EN 12299 N_MV per car-body place."""
    fs = response.sample_rate_hz
    channels = {name: channel_metrics(x, fs, name) for name, x in sorted(response.channels.items())}
    comfort = {}
    for place in ("front", "centre", "rear"):
        az = response.channels.get(f"carbody_{place}_z")
        if az is None:
            continue
        ax = response.channels.get(f"carbody_{place}_x")
        ay = response.channels.get(f"carbody_{place}_y")
        comfort[f"carbody_{place}"] = float(en12299_mean_comfort(ax, ay, az, fs))
    return {"channels": channels, "en12299_nmv": comfort}
