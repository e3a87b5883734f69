"""The fleet monitor on a synthetic fleet of the toolkit's own model, with known wear rates.

One small fleet (2 trains, one instrumented car each, 4 recordings over 6 weeks at varying
speed, 40 s each) is made once for the module. Its wheel sets: one wearing into alarm, one
into watch, one worn but still below the watch threshold, one round. Thresholds are given
(watch 0.8 mm, alarm 1.6 mm) so that every true latest value lies at least 20 % from a
threshold; the default thresholds are tested in ``tests/unit/test_monitor_thresholds.py``.

Tolerances: latest ``eccentricity_mm`` and ``trend_mm_per_30d`` of every worn wheel set
within 25 % of the truth (the issue's figures); the states exactly those of the true latest
values; monitor.json of an interrupted (SIGINT) and resumed run with two workers equal,
key for key and number for number, to that of one uninterrupted run with one worker.
"""
from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from monorail_exu.monitoring.run import monitor
from monorail_exu.monitoring.synth_fleet import synthesize_fleet

ROOT = Path(__file__).resolve().parents[2]
WATCH, ALARM = 0.8, 1.6
DAYS = (0, 14, 28, 42)
TRAINS = [
    {"train": "T01", "car": 1, "wear": {"front": (0.3, 1.2)}},                      # 0.3 -> 1.98 mm: alarm
    {"train": "T02", "car": 3, "wear": {"front": (0.15, 0.3), "rear": (0.4, 0.5)}},  # 0.57 ok, 1.10 watch
]


def _true_state(e: float) -> str:
    return "alarm" if e >= ALARM else "watch" if e >= WATCH else "ok"


@pytest.fixture(scope="module")
def fleet(tmp_path_factory):
    root = tmp_path_factory.mktemp("fleet")
    truth = synthesize_fleet(root / "fleet", TRAINS, days=DAYS, duration_s=40.0, seed=7)
    return root, truth


@pytest.fixture(scope="module")
def one_worker(fleet):
    root, _ = fleet
    t0 = time.perf_counter()
    result = monitor(str(root / "fleet"), root / "out1", watch_mm=WATCH, alarm_mm=ALARM, workers=1)
    print(f"one worker: {result.computed} recordings in {time.perf_counter() - t0:.1f} s")
    return result


def _latest_truth(truth: dict, train: str, car: int, bogie: str) -> float:
    recs = [r for r in truth["recordings"] if r["train"] == train and r["car"] == car]
    return max(recs, key=lambda r: r["recorded_at"])["equivalent_mm"][bogie]


def test_states_eccentricities_and_trends_follow_the_truth(fleet, one_worker):
    _, truth = fleet
    assert one_worker.skipped == []
    assert len(one_worker.wheels) == 4
    for ws in truth["wheel_sets"]:
        w = next(x for x in one_worker.wheels
                 if (x["train"], x["car"], x["bogie"]) == (ws["train"], ws["car"], ws["bogie"]))
        true_latest = _latest_truth(truth, ws["train"], ws["car"], ws["bogie"])
        name = f"{ws['train']} car {ws['car']} {ws['bogie']}"
        assert w["recordings"] == len(DAYS)
        assert w["state"] == _true_state(true_latest), f"{name}: {w['state']} (latest {w['eccentricity_mm']} mm)"
        if ws["rate_mm_per_30d"] == 0:          # round: never leaves ok
            assert w["state"] == "ok" and w["eccentricity_mm"] < 0.3 * WATCH, name
            continue
        err_e = w["eccentricity_mm"] / true_latest - 1
        err_t = w["trend_mm_per_30d"] / ws["rate_mm_per_30d"] - 1
        print(f"{name}: latest {w['eccentricity_mm']:.3f} mm (truth {true_latest:.3f}, {100 * err_e:+.1f} %), "
              f"trend {w['trend_mm_per_30d']:.3f} mm/30 d (truth {ws['rate_mm_per_30d']:.3f}, {100 * err_t:+.1f} %), "
              f"state {w['state']}, alarm expected {w['alarm_expected']}")
        assert abs(err_e) <= 0.25, name
        assert abs(err_t) <= 0.25, name
        for h in w["history"]:
            assert set(h["orders_mm"]) == {"1", "2", "3"} and h["speed_kmh"][0] < h["speed_kmh"][1]
    out = one_worker.out
    assert (out / "fleet.csv").read_text().splitlines()[0] == ("train,car,bogie,state,eccentricity_mm,"
                                                              "trend_mm_per_30d,alarm_expected,recordings,"
                                                              "last_recorded_at")
    assert {p.name for p in (out / "plots").iterdir()} == {"T01_car1.png", "T02_car3.png"}
    assert "T01, car 1, front bogie" in (out / "report.md").read_text().split("## In watch")[0]
    assert len(one_worker.to_dataframe()) == 4 and "alarm=1" in repr(one_worker)


def test_agrees_with_diagnose_and_splits_a_train(fleet, one_worker, tmp_path):
    """The monitor's order-1 values give diagnose's reported wheel_oor eccentricity on the same
    data set (within 5 %; by the spec's rule: the mean over the bogies where ``bogie`` is
    ``both``), and the same recording written as a train's data set (car3_ prefixes) gives
    the same numbers."""
    from monorail_exu.diagnosis import diagnose

    root, _ = fleet
    for train in ("T01", "T02"):
        ws = {x["bogie"]: x["history"][-1] for x in one_worker.wheels if x["train"] == train}
        folder = root / "fleet" / ws["front"]["path"]
        d = diagnose(folder, effects=["wheel_oor"], confirm=False)
        reported = d.fit_of("wheel_oor").parameters
        ours = {b: ws[b]["eccentricity_mm"] for b in ("front", "rear")}
        value = 0.5 * (ours["front"] + ours["rear"]) if reported["bogie"] == "both" else ours[reported["bogie"]]
        print(f"{train}: monitor {ours} mm, diagnose wheel_oor {reported}")
        assert abs(value / reported["eccentricity_mm"] - 1) <= 0.05, train
    latest = ws["rear"]

    train = tmp_path / "train" / "rec"
    train.mkdir(parents=True)
    import yaml

    manifest = yaml.safe_load((folder / "manifest.yaml").read_text())
    manifest.pop("car")
    manifest["train_cars"] = 4
    (train / "manifest.yaml").write_text(yaml.safe_dump(manifest))
    for run in manifest["runs"]:
        lines = (folder / run["file"]).read_text().splitlines()
        head = ",".join(c if c in ("time", "speed_kmh") else f"car3_{c}" for c in lines[0].split(","))
        (train / run["file"]).write_text("\n".join([head] + lines[1:]) + "\n")
    r = monitor(str(tmp_path / "train"), tmp_path / "out", watch_mm=WATCH, alarm_mm=ALARM, workers=1)
    assert [(x["car"], x["bogie"]) for x in r.wheels] == [(3, "front"), (3, "rear")]
    assert r.wheels[1]["history"][0]["orders_mm"] == latest["orders_mm"]


def test_incremental_run_reads_only_the_new_recording(fleet, one_worker, tmp_path, monkeypatch):
    import monorail_exu.files.measurement as measurement
    import monorail_exu.monitoring.discover as discover

    root, _ = fleet
    shutil.copytree(root / "fleet", tmp_path / "fleet")          # copy2: the files keep their times
    shutil.copytree(one_worker.out, tmp_path / "out")
    new = synthesize_fleet(tmp_path / "new", [TRAINS[1]], days=(56,), duration_s=40.0, seed=8)
    rel = new["recordings"][0]["path"]
    shutil.copytree(tmp_path / "new" / rel, tmp_path / "fleet" / rel)
    reads, hashes = [], []
    real_read, real_key = measurement.read_measurement, discover.content_key
    monkeypatch.setattr(measurement, "read_measurement", lambda f: reads.append(str(f)) or real_read(f))
    monkeypatch.setattr(discover, "content_key", lambda f, n: hashes.append(str(f)) or real_key(f, n))
    r = monitor(str(tmp_path / "fleet"), tmp_path / "out", watch_mm=WATCH, alarm_mm=ALARM, workers=1)
    assert [Path(p).relative_to(tmp_path / "fleet").as_posix() for p in reads] == [rel]
    assert [Path(p).relative_to(tmp_path / "fleet").as_posix() for p in hashes] == [rel]
    assert (r.computed, r.reused) == (1, len(DAYS) * len(TRAINS))
    before = {(w["train"], w["car"], w["bogie"]): w["history"] for w in one_worker.wheels}
    for w in r.wheels:
        old = before[(w["train"], w["car"], w["bogie"])]
        new_entries = [h for h in w["history"] if h["path"] == rel]
        assert [h for h in w["history"] if h["path"] != rel] == old
        assert len(new_entries) == (1 if w["train"] == "T02" else 0)


def test_interrupted_and_resumed_on_two_workers_equals_one_uninterrupted_run(fleet, one_worker):
    """SIGINT while the recordings are analysed on two workers; the rerun (two workers) writes
    the monitor.json of the uninterrupted one-worker run: resumable, and independent of the
    number of workers."""
    root, _ = fleet
    out = root / "out2"
    cmd = [sys.executable, "-m", "monorail_exu.cli.main", "monitor", str(root / "fleet"), "--out", str(out),
           "--watch-mm", str(WATCH), "--alarm-mm", str(ALARM), "--workers", "2", "--quiet"]
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)

    def finished():
        return [p for p in (out / "recordings").glob("*.json") if p.name != "index.json"] if out.exists() else []

    deadline = time.monotonic() + 600
    while len(finished()) < 2 and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.2)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    kept = len(finished())
    print(f"interrupted with {kept} of {len(DAYS) * len(TRAINS)} recordings kept: {err.strip()}")
    assert proc.returncode == 130, err
    assert 2 <= kept < len(DAYS) * len(TRAINS)
    assert not (out / "monitor.json").exists()
    done = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, done.stderr
    assert f"{len(DAYS) * len(TRAINS) - kept} recordings analysed, {kept} from the cache" in done.stdout
    assert json.loads((out / "monitor.json").read_text()) == json.loads((one_worker.out / "monitor.json").read_text())


def test_synth_fleet_and_monitor_commands_with_the_default_thresholds(tmp_path, capsys):
    """The two commands end to end: one recording of a wheel worn to 0.5 mm, the default
    thresholds derived from ride comfort (their basis in monitor.json)."""
    import yaml

    from monorail_exu.cli.main import main

    assert main(["synth-fleet", "--out", str(tmp_path / "fleet"), "--train", "T09:2:front=0.5/0.3", "--days", "0",
                 "--duration-s", "40", "--truth", str(tmp_path / "truth.yaml"), "--quiet"]) == 0
    truth = yaml.safe_load((tmp_path / "truth.yaml").read_text())
    assert truth["recordings"][0]["equivalent_mm"] == {"front": 0.5, "rear": 0.0}
    manifest = yaml.safe_load((tmp_path / "fleet" / truth["recordings"][0]["path"] / "manifest.yaml").read_text())
    assert (manifest["train"], manifest["car"]) == ("T09", 2)
    assert main(["monitor", str(tmp_path / "fleet"), "--out", str(tmp_path / "out"), "--workers", "1",
                 "--quiet"]) == 0
    out = capsys.readouterr().out
    assert "2 wheel sets (0 alarm, 0 watch, 2 ok); 1 recordings analysed" in out
    doc = json.loads((tmp_path / "out" / "monitor.json").read_text())
    assert 0.5 < doc["thresholds"]["watch_mm"] < doc["thresholds"]["alarm_mm"] < 2.0
    assert "Sperling" in doc["thresholds"]["basis"]
    front = doc["wheels"][0]
    assert front["bogie"] == "front" and abs(front["eccentricity_mm"] / 0.5 - 1) <= 0.25


def test_on_a_dask_cluster_the_same_numbers(fleet, one_worker, tmp_path):
    """Two recordings' results removed from a finished run's cache are computed again on a
    Dask LocalCluster (two single-threaded worker processes): the same monitor.json."""
    distributed = pytest.importorskip("distributed")
    root, _ = fleet
    out = tmp_path / "out"
    shutil.copytree(one_worker.out, out)
    results = sorted(p for p in (out / "recordings").glob("*.json") if p.name != "index.json")
    for p in results[:2]:
        p.unlink()
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cl, \
            distributed.Client(cl) as client:
        r = monitor(str(root / "fleet"), out, watch_mm=WATCH, alarm_mm=ALARM, scheduler=client)
    assert (r.computed, r.reused) == (2, len(DAYS) * len(TRAINS) - 2)
    assert json.loads((out / "monitor.json").read_text()) == json.loads((one_worker.out / "monitor.json").read_text())
