"""Runs at varying speed: the measurement format's optional per-sample column ``speed_kmh``
(docs/measurement-format.md, "Runs at varying speed")."""
from __future__ import annotations

import warnings

import numpy as np
import pytest
import yaml

from monorail_exu.errors import MeasurementError
from monorail_exu.files.measurement import MEASUREMENT_FORMAT, read_measurement, write_measurement
from monorail_exu.response import Response

RUN = "ramp.csv"


def _ramp(fs=100.0, duration=12.0):
    """A run accelerating linearly from 30 to 60 km/h: time, channels, speed."""
    t = np.arange(int(round(fs * duration))) / fs
    rng = np.random.default_rng(3)
    cols = {"carbody_front_z": rng.standard_normal(t.size), "bogie_front_z": rng.standard_normal(t.size)}
    speed = 30.0 + 30.0 * t / t[-1]
    return t, cols, speed


def _make(tmp_path, t, cols, speed, manifest_speed="absent", speed_cells=None):
    """A data set of one run with a ``speed_kmh`` column; ``speed_cells`` replaces cells (line -> text)."""
    speed_text = [repr(float(v)) for v in speed]
    for line, text in (speed_cells or {}).items():
        speed_text[line - 2] = text
    rows = ["time,carbody_front_z,bogie_front_z,speed_kmh"]
    for i in range(t.size):
        front, bogie = float(cols["carbody_front_z"][i]), float(cols["bogie_front_z"][i])
        rows.append(f"{float(t[i])!r},{front!r},{bogie!r},{speed_text[i]}")
    (tmp_path / RUN).write_text("\n".join(rows) + "\n")
    entry = {"file": RUN}
    if manifest_speed != "absent":
        entry["speed_kmh"] = manifest_speed
    (tmp_path / "manifest.yaml").write_text(yaml.safe_dump({"format": MEASUREMENT_FORMAT, "runs": [entry]}))
    return tmp_path


def _error(folder) -> str:
    with pytest.raises(MeasurementError) as info:
        read_measurement(folder)
    msg = str(info.value)
    assert "\n" not in msg
    return msg


def test_a_run_with_the_column_is_read_at_varying_speed_without_a_manifest_speed(tmp_path):
    t, cols, speed = _ramp()
    with warnings.catch_warnings():
        warnings.simplefilter("error")          # the column is known: no "ignored" warning
        (r,) = read_measurement(_make(tmp_path, t, cols, speed)).runs
    assert r.varying_speed
    np.testing.assert_array_equal(r.speed_samples_kmh, speed)
    np.testing.assert_array_equal(r.speed_series_kmh, speed)
    assert r.speed_kmh == pytest.approx(45.0, rel=1e-12)       # the ramp's mean, 30 + 60 / 2
    assert r.mean_speed_kmh == pytest.approx(45.0, rel=1e-12)
    assert set(r.channels) == set(cols)                        # speed is not a channel


def test_a_manifest_speed_within_5_percent_of_the_mean_is_accepted(tmp_path):
    t, cols, speed = _ramp()
    (r,) = read_measurement(_make(tmp_path, t, cols, speed, manifest_speed=45.0 * 1.049)).runs
    assert r.speed_kmh == pytest.approx(45.0, rel=1e-12)       # the column's mean, not the manifest's


def test_a_manifest_speed_more_than_5_percent_off_is_refused(tmp_path):
    t, cols, speed = _ramp()
    msg = _error(_make(tmp_path, t, cols, speed, manifest_speed=48.0))
    assert msg == ("manifest.yaml: runs[0].speed_kmh: 48.0 km/h differs from the mean of column 'speed_kmh' "
                   "of ramp.csv (45.0 km/h) by 6.66667 %, at most 5 % allowed")


@pytest.mark.parametrize("text, problem", [("", "empty cell"), ("nan", "NaN"), ("0", "speed must be > 0, got 0.0"),
                                           ("-3.5", "speed must be > 0, got -3.5")])
def test_bad_speed_cells_are_refused_naming_file_line_and_column(tmp_path, text, problem):
    t, cols, speed = _ramp()
    msg = _error(_make(tmp_path, t, cols, speed, speed_cells={57: text}))
    assert msg == f"ramp.csv: column 'speed_kmh', line 57: {problem}"


def test_without_the_column_a_manifest_speed_is_still_required(tmp_path):
    t = np.arange(1100) / 100.0
    (tmp_path / "run.csv").write_text("time,carbody_front_z\n" + "".join(f"{float(x)!r},0.0\n" for x in t))
    (tmp_path / "manifest.yaml").write_text(yaml.safe_dump({"format": MEASUREMENT_FORMAT,
                                                            "runs": [{"file": "run.csv"}]}))
    assert _error(tmp_path) == "manifest.yaml: runs[0].speed_kmh: missing"
    (tmp_path / "manifest.yaml").write_text(yaml.safe_dump({"format": MEASUREMENT_FORMAT,
                                                            "runs": [{"file": "run.csv", "speed_kmh": 50}]}))
    (r,) = read_measurement(tmp_path).runs
    assert not r.varying_speed and r.speed_samples_kmh is None and r.mean_speed_kmh == 50.0
    np.testing.assert_array_equal(r.speed_series_kmh, np.full(t.size, 50.0))


def test_the_writer_writes_the_column_and_its_mean_and_reads_back(tmp_path):
    t, cols, speed = _ramp()
    run = Response(time=t, channels=cols, speed_kmh=45.0, name=RUN, speed_samples_kmh=speed)
    constant = Response(time=t, channels=cols, speed_kmh=50.0, name="steady.csv")
    write_measurement(tmp_path, [run, constant])
    manifest = yaml.safe_load((tmp_path / "manifest.yaml").read_text())
    assert manifest["runs"][0]["speed_kmh"] == pytest.approx(45.0, rel=1e-12)
    assert (tmp_path / RUN).read_text().splitlines()[0] == "time,carbody_front_z,bogie_front_z,speed_kmh"
    assert "speed_kmh" not in (tmp_path / "steady.csv").read_text().splitlines()[0]
    back = read_measurement(tmp_path)
    np.testing.assert_allclose(back.runs[0].speed_samples_kmh, speed, rtol=5e-10)   # 10 significant digits
    assert back.runs[1].speed_samples_kmh is None and back.runs[1].speed_kmh == 50.0


@pytest.mark.parametrize("change, message", [
    (lambda v: v[:-1], "ramp.csv: column 'speed_kmh': (1199,) samples, time has (1200,)"),
    (lambda v: np.where(np.arange(v.size) == 7, np.nan, v), "ramp.csv: column 'speed_kmh', sample 7: NaN"),
    (lambda v: np.where(np.arange(v.size) == 9, 0.0, v),
     "ramp.csv: column 'speed_kmh', sample 9: speed must be > 0, got 0.0"),
    (lambda v: v * 1.2, "ramp.csv: speed_kmh 45.0 km/h differs from the mean of the per-sample speed (54.0 km/h) "
                        "by 16.6667 %, at most 5 % allowed"),
])
def test_the_writer_refuses_what_the_reader_would_refuse_and_writes_nothing(tmp_path, change, message):
    t, cols, speed = _ramp()
    run = Response(time=t, channels=cols, speed_kmh=45.0, name=RUN, speed_samples_kmh=change(speed))
    with pytest.raises(MeasurementError) as info:
        write_measurement(tmp_path / "set", [run])
    assert str(info.value) == message
    assert not (tmp_path / "set").exists()
