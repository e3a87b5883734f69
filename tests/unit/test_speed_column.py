"""The per-sample ``speed_kmh`` column of a run at varying speed: written from
``Response.speed_samples_kmh`` with the manifest speed its mean, read back there (not a
channel), refused where a cell is not a speed."""
import warnings

import numpy as np
import pytest
import yaml

from monorail_exu.errors import MeasurementError
from monorail_exu.files.measurement import read_measurement, write_measurement
from monorail_exu.response import Response


def ramp_run(speed=None) -> Response:
    t = np.arange(2000) / 200.0
    speed = 30 + 3 * t if speed is None else speed
    return Response(t, {"carbody_front_z": np.sin(t)}, float(np.mean(speed)), name="run_ramp.csv",
                    speed_samples_kmh=speed)


def test_round_trip(tmp_path):
    with warnings.catch_warnings():
        warnings.simplefilter("error")     # the speed column is not an unknown column
        write_measurement(tmp_path, [ramp_run()])
        m = read_measurement(tmp_path)
    r = m.runs[0]
    assert list(r.channels) == ["carbody_front_z"]
    np.testing.assert_allclose(r.speed_samples_kmh, 30 + 3 * r.time, rtol=5e-10)
    manifest = yaml.safe_load((tmp_path / "manifest.yaml").read_text())
    assert manifest["runs"][0]["speed_kmh"] == pytest.approx(30 + 3 * np.mean(r.time), rel=1e-12)


def test_writer_refuses_a_bad_speed(tmp_path):
    bad = 30 + np.zeros(2000)
    bad[5] = 0.0
    with pytest.raises(MeasurementError, match="run_ramp.csv: column 'speed_kmh', sample 5: speed must be > 0, got 0"):
        write_measurement(tmp_path / "x", [ramp_run(bad)])
    assert not (tmp_path / "x").exists()


def test_reader_refuses_a_non_positive_speed(tmp_path):
    write_measurement(tmp_path, [ramp_run()])
    path = tmp_path / "run_ramp.csv"
    lines = path.read_text().split("\n")
    cells = lines[4].split(",")
    lines[4] = ",".join([*cells[:-1], "-1"])
    path.write_text("\n".join(lines))
    with pytest.raises(MeasurementError, match=r"run_ramp.csv: column 'speed_kmh', line 5: speed must be > 0, got -1"):
        read_measurement(tmp_path)
