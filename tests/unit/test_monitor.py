"""Fleet monitor parts without a simulation: trend, state rule, identities, skipping, car split."""
from __future__ import annotations

import datetime as dt
import json

import numpy as np
import pytest

from monorail_exu.files.measurement import Measurement
from monorail_exu.monitoring.cars import split_cars
from monorail_exu.monitoring.discover import identity
from monorail_exu.monitoring.run import monitor
from monorail_exu.monitoring.wheelsets import summarise, theil_sen
from monorail_exu.response import Response


def _history(values, start="2027-03-01T08:00:00+08:00", step_days=7.0):
    t0 = dt.datetime.fromisoformat(start)
    return [{"recorded_at": (t0 + dt.timedelta(days=k * step_days)).isoformat(), "eccentricity_mm": v}
            for k, v in enumerate(values)]


def test_theil_sen_known_line_with_an_outlier():
    t = np.array([0.0, 7, 14, 21, 28])
    e = 0.1 + 0.02 * t
    e[2] += 5.0
    slope, intercept = theil_sen(t, e)
    assert slope == pytest.approx(0.02, abs=1e-12) and intercept == pytest.approx(0.1, abs=1e-12)
    assert theil_sen(np.array([3.0, 3.0]), np.array([1.0, 2.0])) is None


def test_a_single_high_recording_among_lower_ones_keeps_the_state():
    s = summarise(_history([0.3, 0.31, 2.5, 0.3, 0.32]), 0.8, 1.6)
    assert s["state"] == "ok" and s["eccentricity_mm"] == 0.32


def test_steady_growth_sets_state_trend_and_the_expected_alarm_date():
    # 0.2 mm + 0.1 mm per 7 days: 0.6 mm on day 28; the trend 30 * 0.1 / 7 mm per 30 days (4 decimals)
    s = summarise(_history([0.2, 0.3, 0.4, 0.5, 0.6]), 0.5, 1.6)
    assert s["state"] == "watch"
    assert s["trend_mm_per_30d"] == pytest.approx(30 * 0.1 / 7, abs=1e-4)
    # 1.0 mm to go at 0.1 mm per 7 days: 70 days after 2027-03-29
    assert s["alarm_expected"] == "2027-06-07"
    assert summarise(_history([1.7, 1.8, 1.9]), 0.5, 1.6)["alarm_expected"] is None      # already past
    assert summarise(_history([0.5, 0.4, 0.3]), 0.8, 1.6)["alarm_expected"] is None      # not growing
    assert summarise(_history([None, None]), 0.8, 1.6)["state"] == "ok"


def _manifest(folder, text):
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "manifest.yaml").write_text(text)
    return folder


def test_identity_names_the_missing_key(tmp_path):
    base = "format: monorail-measurement/1\nruns: [{file: a.csv, speed_kmh: 50}]\n"
    ok = _manifest(tmp_path / "a", base + "train: T07\ncar: 3\nrecorded_at: 2027-03-14T08:15:00+08:00\n")
    assert identity(ok) == ("T07", 3, "2027-03-14T08:15:00+08:00", None)
    assert "train: missing" in identity(_manifest(tmp_path / "b", base + "car: 3\n"))[3]
    assert "recorded_at: missing" in identity(_manifest(tmp_path / "c", base + "train: T1\ncar: 1\n"))[3]
    assert "car: missing" in identity(_manifest(tmp_path / "d", base + "train: T1\nrecorded_at: "
                                                                      "2027-03-14T08:15:00+08:00\n"))[3]
    assert "time zone" in identity(_manifest(tmp_path / "e", base + "train: T1\ncar: 1\nrecorded_at: "
                                                                    "2027-03-14T08:15:00\n"))[3]
    train = _manifest(tmp_path / "f", base + "train: T1\ntrain_cars: 6\nrecorded_at: 2027-03-14T08:15:00Z\n")
    assert identity(train) == ("T1", None, "2027-03-14T08:15:00Z", None)


def test_bad_recordings_are_skipped_one_line_each_and_nothing_stops(tmp_path):
    fleet = tmp_path / "fleet"
    when = "recorded_at: 2027-03-14T08:15:00+08:00\n"
    _manifest(fleet / "T1" / "a", "format: monorail-measurement/1\nruns:\n  - file: run.csv\n    speed_kmh: 50\n"
              "train: T1\ncar: 1\n" + when)
    (fleet / "T1" / "a" / "run.csv").write_text("time,carbody_front_z\n0.0,0.1\n0.01,\n")
    _manifest(fleet / "T1" / "b", "format: monorail-measurement/9\nruns: [{file: r.csv}]\ntrain: T1\ncar: 1\n"
              "recorded_at: 2027-03-15T08:15:00+08:00\n")
    _manifest(fleet / "T2" / "c", "format: monorail-measurement/1\nruns: [{file: r.csv}]\ncar: 1\n" + when)
    _manifest(fleet / "T2" / "d", "format: [\n")
    r = monitor(str(fleet), tmp_path / "out", watch_mm=0.8, alarm_mm=1.6, workers=1)
    reasons = {s["path"]: s["reason"] for s in r.skipped}
    assert set(reasons) == {"T1/a", "T1/b", "T2/c", "T2/d"}
    assert all("\n" not in x and x for x in reasons.values())
    assert "run.csv" in reasons["T1/a"] and str(fleet) not in reasons["T1/a"]
    assert "format" in reasons["T1/b"] and "train: missing" in reasons["T2/c"]
    doc = json.loads((tmp_path / "out" / "monitor.json").read_text())
    assert doc["format"] == "monorail-monitor/1" and doc["wheels"] == [] and doc["fleet"] == str(fleet)
    assert doc["thresholds"]["watch_mm"] == 0.8


def test_the_same_instant_in_another_time_zone_is_a_duplicate(tmp_path):
    fleet = tmp_path / "fleet"
    text = ("format: monorail-measurement/1\nruns: [{file: r.csv, speed_kmh: 50}]\ntrain: T1\ncar: 2\n"
            "recorded_at: ")
    _manifest(fleet / "z_first_in_time", text + "2027-03-14T08:15:00+08:00\n")
    _manifest(fleet / "a_same_instant", text + "2027-03-14T00:15:00Z\n")
    r = monitor(str(fleet), tmp_path / "out", watch_mm=0.8, alarm_mm=1.6, workers=1)
    reasons = {s["path"]: s["reason"] for s in r.skipped}
    assert reasons["z_first_in_time"].startswith("duplicate of a_same_instant")


def test_out_holding_the_fleet_is_refused(tmp_path):
    from monorail_exu.errors import UsageError

    (tmp_path / "fleet").mkdir()
    with pytest.raises(UsageError, match="holds the fleet folder"):
        monitor(str(tmp_path / "fleet"), tmp_path, watch_mm=0.8, alarm_mm=1.6)
    with pytest.raises(UsageError, match="fleet folder not found"):
        monitor(str(tmp_path / "nowhere"), tmp_path / "out", watch_mm=0.8, alarm_mm=1.6)
    with pytest.raises(UsageError, match="above"):
        monitor(str(tmp_path / "fleet"), tmp_path / "out", watch_mm=2.0, alarm_mm=1.0)


def test_split_cars_strips_the_prefix_per_car(tmp_path):
    t = np.arange(0, 1, 0.01)
    run = Response(t, {"car1_carbody_front_z": t * 1.0, "car3_carbody_front_z": t * 3.0, "car3_bogie_rear_z": t},
                   50.0, source="measurement", name="r.csv")
    m = Measurement(tmp_path, [run], vehicle="chongqing-l2", manifest={"cars": ["a", {"vehicle": "b"}, "c"]},
                    train_cars=3)
    cars = split_cars(m)
    assert [k for k, _ in cars] == [1, 3]
    assert set(cars[1][1].runs[0].channels) == {"carbody_front_z", "bogie_rear_z"}
    assert cars[1][1].runs[0].channels["carbody_front_z"][-1] == pytest.approx(3 * t[-1])
    assert (cars[0][1].vehicle, cars[1][1].vehicle) == ("a", "c")
    plain = Measurement(tmp_path, [Response(t, {"carbody_front_z": t}, 50.0)], car=2)
    assert [k for k, _ in split_cars(plain, 2)] == [2]


def test_cli_monitor_bad_flag_and_missing_fleet_exit_2(tmp_path, capsys):
    from monorail_exu.cli.main import main

    assert main(["monitor", str(tmp_path / "nowhere"), "--out", str(tmp_path / "o"), "--watch-mm", "1",
                 "--alarm-mm", "2"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "fleet folder not found" in err[0]


def test_histories_are_in_time_order_whatever_the_paths_and_say_why_a_number_is_missing(tmp_path):
    from monorail_exu.monitoring.discover import Recording
    from monorail_exu.monitoring.run import assemble

    def result(front, rear_note=None):
        rear = {"orders_mm": None, "note": rear_note} if rear_note else {"orders_mm": {"1": 0.1, "2": 0.0, "3": 0.0},
                                                                        "note": None}
        return {"cars": {"2": {"bogies": {"front": {"orders_mm": {"1": front, "2": 0.0, "3": 0.0}, "note": None},
                                          "rear": rear}, "speed_kmh": [40.0, 60.0]}}}

    recs = [Recording("a_late", tmp_path, "k1", "T1", 2, "2027-03-20T08:00:00+08:00"),
            Recording("b_early", tmp_path, "k2", "T1", 2, "2027-03-01T08:00:00+08:00"),
            Recording("c_middle", tmp_path, "k3", "T1", 2, "2027-03-10T01:00:00Z"),
            Recording("d_short", tmp_path, "k4", "T1", 2, "2027-03-25T08:00:00+08:00")]
    results = {"k1": result(0.9, "no channel above the rear bogie"), "k2": result(0.3), "k3": result(0.6),
               "k4": {"cars": {"2": {"error": "run.csv: 12 s of data is too short"}}}}
    doc = assemble("fleet", {"watch_mm": 0.8, "alarm_mm": 1.6, "basis": "given"}, recs, results, [], [])
    front, rear = doc["wheels"]
    assert [h["path"] for h in front["history"]] == ["b_early", "c_middle", "a_late", "d_short"]
    assert front["eccentricity_mm"] == 0.9 and front["recordings"] == 4      # the latest with a number
    assert front["history"][-1]["eccentricity_mm"] is None and "too short" in front["history"][-1]["note"]
    assert rear["history"][2]["orders_mm"] is None and "rear bogie" in rear["history"][2]["note"]
    assert front["trend_mm_per_30d"] > 0 and front["state"] == "watch"


def test_a_car_s_trend_plot_has_its_points_trend_thresholds_and_labelled_axes():
    """The trend plot of ``plots/<train>_car<k>.png``, drawn from monitor.json's entries: the
    measured points and the trend line of each bogie, the two thresholds, axes with units."""
    from monorail_exu.monitoring.plots import plot_car
    from tests.figures import assert_axes_labelled

    def entry(bogie, values, trend, level, state):
        days = ("2027-03-01T08:00:00+08:00", "2027-03-15T08:00:00+08:00", "2027-03-29T08:00:00+08:00")
        return {"bogie": bogie, "state": state, "trend_mm_per_30d": trend, "level_mm": level,
                "history": [{"recorded_at": d, "eccentricity_mm": v} for d, v in zip(days, values)]}

    wheels = [entry("front", [0.3, 0.6, 0.9], 0.64, 0.9, "watch"), entry("rear", [0.1, None, 0.1], 0.0, 0.1, "ok")]
    fig = plot_car(wheels, {"watch_mm": 0.85, "alarm_mm": 1.17}, "T01, car 1")
    assert_axes_labelled(fig)
    ax = fig.get_axes()[0]
    labels = [line.get_label() for line in ax.lines]
    assert "front bogie (watch)" in labels and "rear bogie (ok)" in labels
    assert "watch 0.85 mm" in labels and "alarm 1.17 mm" in labels
    front = next(line for line in ax.lines if line.get_label() == "front bogie (watch)")
    assert list(front.get_ydata()) == [0.3, 0.6, 0.9]
    assert sum(1 for line in ax.lines if line.get_linestyle() == "-") == 2   # one trend line per bogie
