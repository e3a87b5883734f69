"""The default time step keeps amplitudes within 1 % up to 20 Hz against a 0.25 ms reference,
on the main case (6 mm out-of-round: the Fiala guide-tyre forces are nonlinear enough
there to put a visible third harmonic at 16.8 Hz)."""
import numpy as np
import pytest

from monorail_exu.analysis.spectra import amplitude_spectrum
from monorail_exu.config.case import load_case
from monorail_exu.simulation.run import simulate_run
from tests.conftest import CASES, short


@pytest.fixture(scope="module")
def pair():
    changes = short({"run.sample_rate_hz": 400.0}, duration=10.0, run_in=6.0)
    default = load_case(CASES / "chongqing_oor.yaml", changes)
    reference = default.with_overrides({"solver.step_s": 0.00025})
    assert default.solver.step_s == 0.002
    return simulate_run(default, 60.0).response, simulate_run(reference, 60.0).response


@pytest.mark.parametrize("channel", ["carbody_front_z", "carbody_rear_z", "bogie_front_z", "bogie_rear_z"])
def test_band_amplitudes_within_one_percent_to_20_hz(pair, channel):
    run, ref = pair
    f, a = amplitude_spectrum(run[channel], run.sample_rate_hz, window="hann")
    _, a_ref = amplitude_spectrum(ref[channel], ref.sample_rate_hz, window="hann")
    edges = np.arange(0.5, 20.5, 1.0)
    for lo, hi in zip(edges[:-1], edges[1:]):
        band = (f >= lo) & (f < hi)
        ratio = np.sqrt(np.sum(a[band] ** 2) / np.sum(a_ref[band] ** 2))
        assert ratio == pytest.approx(1.0, abs=0.01), f"{channel} {lo:g}-{hi:g} Hz"
