"""A simulated data set written out as a logger's MDF 4 file and imported back is the same data set."""
from __future__ import annotations

import numpy as np
import pytest

from monorail_exu.cli.main import main
from monorail_exu.config.case import load_case
from monorail_exu.files.measurement import read_measurement, write_measurement
from monorail_exu.simulation.run import simulate_run
from tests.conftest import CASES, short

G = 9.80665
SPEED = 60.0


@pytest.fixture(scope="module")
def simulated(tmp_path_factory):
    """A 10 s simulated run at 60 km/h (15 channels, 200 Hz) as a measured data set, read back."""
    case = load_case(CASES / "chongqing_oor.yaml", short(run_in=1.0))
    folder = tmp_path_factory.mktemp("simulated") / "set"
    write_measurement(folder, [simulate_run(case, SPEED).response], vehicle="chongqing-l2")
    return read_measurement(folder)


def _to_mdf4(run, path, with_speed: bool):
    """The run as a logger would store it: car-body channels in g on one sensor axis sign, bogies in m/s^2."""
    from asammdf import MDF, Signal

    signals = []
    for name, x in run.channels.items():
        source = f"LOG_{name}"
        if name.startswith("carbody"):
            signals.append(Signal(-x / G, run.time, name=source, unit="g"))    # sensor axis reversed
        else:
            signals.append(Signal(x, run.time, name=source, unit="m/s^2"))
    if with_speed:
        signals.append(Signal(np.full(run.time.size, SPEED / 3.6), run.time, name="v", unit="m/s"))
    mdf = MDF(version="4.10")
    mdf.append(signals)
    saved = mdf.save(path, overwrite=True)
    mdf.close()
    return saved


def _map(path, run, speed, remove_offset):
    lines = ["format: monorail-import-map/1", "vehicle: chongqing-l2", "channels:"]
    for name in run.channels:
        unit, sign = ("g", -1) if name.startswith("carbody") else ("m/s^2", 1)
        lines.append(f"  LOG_{name}: {{channel: {name}, unit: {unit}, sign: {sign}}}")
    lines.append(f"speed: {speed}")
    lines.append(f"remove_offset: {'true' if remove_offset else 'false'}")
    path.write_text("\n".join(lines) + "\n")
    return path


def test_mdf4_round_trip_gives_the_same_data_set(simulated, tmp_path, capsys):
    """Offsets kept and a constant speed: every value as the original to the format's 10 significant
    digits (the unit and sign conversion is the only rounding), the manifest's speed and vehicle alike."""
    (run,) = simulated.runs
    source = _to_mdf4(run, tmp_path / "logger.mf4", with_speed=False)
    mapping = _map(tmp_path / "map.yaml", run, f"{{constant_kmh: {SPEED}}}", remove_offset=False)
    assert main(["import", str(source), "--map", str(mapping), "--out", str(tmp_path / "back")]) == 0
    capsys.readouterr()
    back = read_measurement(tmp_path / "back")
    assert back.vehicle == "chongqing-l2" and len(back) == 1
    (imported,) = back.runs
    np.testing.assert_array_equal(imported.time, run.time)
    assert imported.speed_kmh == SPEED and imported.speed_samples_kmh is None
    assert set(imported.channels) == set(run.channels) and len(run.channels) == 15
    for name, x in run.channels.items():
        scale = np.max(np.abs(x))
        np.testing.assert_allclose(imported[name], x, rtol=0, atol=1e-9 * scale, err_msg=name)


def test_mdf4_round_trip_with_a_speed_channel_and_offsets_removed(simulated, tmp_path, capsys):
    (run,) = simulated.runs
    source = _to_mdf4(run, tmp_path / "logger.mf4", with_speed=True)
    mapping = _map(tmp_path / "map.yaml", run, "{source: v, unit: m/s}", remove_offset=True)
    assert main(["import", str(source), "--map", str(mapping), "--out", str(tmp_path / "back")]) == 0
    capsys.readouterr()
    (imported,) = read_measurement(tmp_path / "back").runs
    np.testing.assert_allclose(imported.speed_samples_kmh, SPEED, rtol=1e-15)
    assert imported.speed_kmh == pytest.approx(SPEED, rel=1e-15)
    for name, x in run.channels.items():
        scale = np.max(np.abs(x))
        np.testing.assert_allclose(imported[name], x - np.mean(x), rtol=0, atol=1e-9 * scale, err_msg=name)
