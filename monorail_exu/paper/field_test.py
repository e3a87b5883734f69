"""The synthetic field test: the stand-in for the study's measurements.

The study's field data is not public. Its counterpart here is the project's own model
of the 6 mm out-of-round case, run over another track seed, with white sensor noise
added (:data:`~monorail_exu.paper.settings.NOISE_DENSITY`)."""
from __future__ import annotations

import numpy as np

from monorail_exu.paper.settings import FIELD_TEST_SEED, NOISE_DENSITY, SPEEDS_KMH, Settings, base_case
from monorail_exu.response import Response
from monorail_exu.simulation.run import simulate_run


def add_sensor_noise(response: Response, seed: int) -> Response:
    """White Gaussian noise of :data:`NOISE_DENSITY` on every channel (one-sided density
    S means variance S fs / 2)."""
    rng = np.random.default_rng(seed)
    fs = response.sample_rate_hz
    channels = {}
    for name, x in sorted(response.channels.items()):
        sigma = np.sqrt(NOISE_DENSITY[name.split("_")[0]] * fs / 2)
        channels[name] = x + rng.normal(0.0, sigma, size=x.shape)
    label = f"6 mm out-of-round model, track seed {FIELD_TEST_SEED:d}, sensor noise"
    meta = dict(response.metadata, synthetic=label)
    return Response(response.time.copy(), channels, response.speed_kmh, "measurement", response.name, meta)


def synthetic_field_test(settings: Settings) -> dict:
    """The stand-in for the study's measurements: speed -> Response."""
    case = base_case(settings, {"track.seed": FIELD_TEST_SEED})
    out = {}
    for i, v in enumerate(SPEEDS_KMH):
        out[v] = add_sensor_noise(simulate_run(case, v).response, seed=100 + i)
    return out

