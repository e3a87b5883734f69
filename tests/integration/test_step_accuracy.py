"""The default time step keeps amplitudes within 1 % up to 20 Hz against a 0.25 ms reference,
on the main case (6 mm out-of-round: the Fiala guide-tyre forces are nonlinear enough
there to put a visible third harmonic at 16.8 Hz).

The run under test can be given another Newton tolerance and both runs another out-of-round
amplitude (options of ``tests/conftest.py``), e.g. to check a looser tolerance where tyres
lift off::

    pytest tests/integration/test_step_accuracy.py --newton-tolerance 1e-6 --oor-amplitude-mm 15

A failing band names its error; the worst band of every channel is printed (``-s``). At 15 mm
the 2 ms step itself misses 1 % in about half the bands, at 1e-8 as at 1e-6 (a 0.5 ms step
keeps them within 1.6 %): there the option compares tolerances, not the step.
"""
import numpy as np
import pytest

from monorail_exu.analysis.spectra import amplitude_spectrum
from monorail_exu.config.case import load_case
from monorail_exu.simulation.run import simulate_run
from tests.conftest import CASES, short

#: 1-Hz bands from 0.5 to 19.5 Hz, Hz.
EDGES = np.arange(0.5, 20.5, 1.0)


@pytest.fixture(scope="module")
def pair(request):
    changes = short({"run.sample_rate_hz": 400.0}, duration=10.0, run_in=6.0)
    amplitude = request.config.getoption("--oor-amplitude-mm")
    if amplitude is not None:
        changes["wheels.out_of_round[0].amplitude_mm"] = amplitude
    default = load_case(CASES / "chongqing_oor.yaml", changes)
    reference = default.with_overrides({"solver.step_s": 0.00025, "solver.newton_tolerance": 1e-8})
    tolerance = request.config.getoption("--newton-tolerance")
    if tolerance is not None:
        default = default.with_overrides({"solver.newton_tolerance": tolerance})
    assert default.solver.step_s == 0.002
    return simulate_run(default, 60.0).response, simulate_run(reference, 60.0).response


def band_ratios(run, ref, channel: str) -> np.ndarray:
    """Amplitude (root of the summed squared Hann-window spectrum) of ``run`` over that of
    ``ref`` in every 1-Hz band of :data:`EDGES`."""
    f, a = amplitude_spectrum(run[channel], run.sample_rate_hz, window="hann")
    _, a_ref = amplitude_spectrum(ref[channel], ref.sample_rate_hz, window="hann")
    out = []
    for lo, hi in zip(EDGES[:-1], EDGES[1:]):
        band = (f >= lo) & (f < hi)
        out.append(np.sqrt(np.sum(a[band] ** 2) / np.sum(a_ref[band] ** 2)))
    return np.array(out)


@pytest.mark.parametrize("channel", ["carbody_front_z", "carbody_rear_z", "bogie_front_z", "bogie_rear_z"])
def test_band_amplitudes_within_one_percent_to_20_hz(pair, channel):
    run, ref = pair
    ratios = band_ratios(run, ref, channel)
    worst = int(np.argmax(np.abs(ratios - 1.0)))
    print(f"\n{channel}: worst band {EDGES[worst]:g}-{EDGES[worst + 1]:g} Hz, error {100 * (ratios[worst] - 1):+.4f} %")
    for lo, hi, ratio in zip(EDGES[:-1], EDGES[1:], ratios):
        assert ratio == pytest.approx(1.0, abs=0.01), f"{channel} {lo:g}-{hi:g} Hz"
