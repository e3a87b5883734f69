"""A train's data set (the format's Trains section): ``car<k>_`` channel prefixes, ``train_cars``.

The reader refuses what the section says a reader must refuse, and keeps the channels of
every car under their prefixed names (the train support of the model and the diagnosis
reads them from there).
"""
from __future__ import annotations

import numpy as np
import pytest

from monorail_exu.cli.main import main
from monorail_exu.errors import MeasurementError
from monorail_exu.files.measurement import read_measurement
from monorail_exu.files.measurement_format import car_channel, has_carbody_z
from tests.unit.test_input_limits import dataset


def train(tmp_path, header: str, manifest: str = "train_cars: 3\n", rows: int = 1200):
    columns = header.count(",")
    return dataset(tmp_path / "ds", manifest, rows=rows, header=header, cell=lambda i: ",".join(["0.1"] * columns))


def refusal(folder) -> str:
    with pytest.raises(MeasurementError) as err:
        read_measurement(folder)
    assert "\n" not in str(err.value)
    return str(err.value)


def test_prefixed_channels_of_a_train_are_read_under_their_names(tmp_path):
    m = read_measurement(train(tmp_path, "time,car1_carbody_front_z,car3_bogie_rear_y,car3_carbody_centre_z"))
    assert m.train_cars == 3 and m.car is None
    assert sorted(m.runs[0].channels) == ["car1_carbody_front_z", "car3_bogie_rear_y", "car3_carbody_centre_z"]
    assert np.all(m.runs[0]["car3_bogie_rear_y"] == 0.1)


def test_a_prefix_beyond_train_cars_is_refused(tmp_path):
    assert refusal(train(tmp_path, "time,car1_carbody_front_z,car4_carbody_front_z")) == (
        "run_1.csv: line 1, column 'car4_carbody_front_z': car 4 is beyond the train's cars 1-3 (train_cars)")


def test_car_zero_and_a_prefix_without_train_cars_are_refused(tmp_path):
    assert "car 0 is beyond the train's cars 1-3" in refusal(train(tmp_path, "time,car0_carbody_front_z"))
    assert refusal(train(tmp_path, "time,car2_carbody_front_z", manifest="")) == (
        "run_1.csv: line 1, column 'car2_carbody_front_z': a car<k>_ prefix needs the manifest's train_cars "
        "(the number of cars of the train)")


def test_a_channel_named_with_and_without_a_prefix_is_refused(tmp_path):
    assert refusal(train(tmp_path, "time,carbody_front_z,bogie_front_z,car2_carbody_front_z")) == (
        "run_1.csv: line 1, column 'car2_carbody_front_z': channel carbody_front_z is named both with and without "
        "a car prefix (fields 2 and 4)")


def test_duplicate_prefixed_channel_is_refused(tmp_path):
    folder = train(tmp_path, "time,car2_carbody_front_z,car2_carbody_front_z")
    assert "duplicate column (fields 2 and 3)" in refusal(folder)


@pytest.mark.parametrize("manifest, problem", [
    ("train_cars: 0\n", "manifest.yaml: train_cars: must be a whole number >= 1 (the number of cars of the train), "
                        "got 0"),
    ("train_cars: 2.5\n", "train_cars: must be a whole number >= 1"),
    ("train_cars: 6\ncar: 7\n", "manifest.yaml: car: 7 is beyond train_cars (6)"),
    ("train_cars: 2\ncars: [chongqing-l2]\n", "manifest.yaml: cars: must be a list of 2 entries (train_cars)"),
    ("cars: [chongqing-l2]\n", "manifest.yaml: cars: given without train_cars"),
    ("train_cars: 2\ncars: [chongqing-l2, 7]\n", "manifest.yaml: cars[1]: must be a vehicle name or {vehicle: NAME}"),
])
def test_train_keys_of_the_manifest(tmp_path, manifest, problem):
    assert problem in refusal(train(tmp_path, "time,carbody_front_z", manifest=manifest))


def test_one_instrumented_car_of_a_train(tmp_path):
    m = read_measurement(train(tmp_path, "time,carbody_front_z", manifest="train_cars: 6\ncar: 3\n"
                                                                           "cars: [a, b, {vehicle: c}, d, e, f]\n"))
    assert (m.train_cars, m.car) == (6, 3) and list(m.runs[0].channels) == ["carbody_front_z"]


def test_names_of_car_channels():
    assert car_channel("car12_bogie_rear_x") == (12, "bogie_rear_x")
    assert car_channel("bogie_rear_x") == (None, "bogie_rear_x")
    assert car_channel("car_bogie_rear_x") is None and car_channel("car1_bogie_x") is None
    assert has_carbody_z(["car2_carbody_rear_z"]) and not has_carbody_z(["car2_bogie_rear_z"])


def test_diagnose_refuses_a_train_data_set_with_one_line(tmp_path, capsys):
    folder = train(tmp_path, "time,car1_carbody_front_z,car2_carbody_front_z", rows=4000)
    assert main(["diagnose", str(folder), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1].startswith("error: ") and "no car-body vertical channel the model of vehicle chongqing-l2" in err[-1]
    assert not (tmp_path / "out").exists()


def _train_run(names):
    from monorail_exu.response import Response

    t = np.arange(1200) / 100.0
    return Response(t, {n: 0.01 * np.sin(t + i) for i, n in enumerate(names)}, 60.0, name="run_60kmh.csv")


def test_a_train_is_written_car_by_car_and_read_back(tmp_path):
    from monorail_exu.files.measurement import write_measurement

    names = ["car2_carbody_front_z", "car1_bogie_rear_y", "car1_carbody_front_z", "car2_bogie_front_x"]
    write_measurement(tmp_path / "ds", [_train_run(names)], extra_manifest={"train_cars": 2})
    header = (tmp_path / "ds" / "run_60kmh.csv").read_text().splitlines()[0]
    assert header == "time,car1_carbody_front_z,car1_bogie_rear_y,car2_carbody_front_z,car2_bogie_front_x"
    m = read_measurement(tmp_path / "ds")
    assert m.train_cars == 2 and sorted(m.runs[0].channels) == sorted(names)


@pytest.mark.parametrize("names, manifest, message", [
    (["car1_carbody_front_z"], {}, "car 1 is not among the train's cars (extra_manifest's train_cars: None)"),
    (["car3_carbody_front_z"], {"train_cars": 2}, "car 3 is not among the train's cars"),
    (["carbody_front_z", "car1_carbody_front_z"], {"train_cars": 2},
     "channel carbody_front_z is named both with and without a car prefix"),
])
def test_the_writer_refuses_what_the_reader_refuses(tmp_path, names, manifest, message):
    from monorail_exu.files.measurement import write_measurement

    with pytest.raises(MeasurementError) as err:
        write_measurement(tmp_path / "ds", [_train_run(names)], extra_manifest=manifest)
    assert message in str(err.value)
    assert not (tmp_path / "ds").exists()
