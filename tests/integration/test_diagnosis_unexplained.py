"""The diagnosis says what it does not know (docs/diagnosis-output.md, ``unexplained`` and the
physical-range rule), and does not crash or blow up on input it accepts.

Every data set is built here: synthetic field tests of :func:`monorail_exu.diagnosis.synth.synthesize`,
changed as a field test would be (a defect deeper than any, runs without track positions,
a recording upsampled from a phone's rate, a speed sensor's dropout, absurd values), and
synthetic signals of a machine that no vehicle model holds. The figures each test prints
are those the README and the report quote.
"""
from __future__ import annotations

import json
import shutil
import sys
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
import yaml
from scipy import signal

from monorail_exu.analysis.resampling import anti_alias_filter
from monorail_exu.diagnosis import diagnose, write_diagnosis
from monorail_exu.diagnosis.effects.local_defect import MAX_DEPTH_MM
from monorail_exu.diagnosis.gap.nuisance import NOISE_MIN
from monorail_exu.diagnosis.records.band import SOURCE_SHARE
from monorail_exu.diagnosis.synth import synthesize
from monorail_exu.diagnosis.verdict.judge import UNEXPLAINED_GAP_DB
from monorail_exu.files.measurement import read_measurement, write_measurement
from monorail_exu.response import Response

FS = 200.0
DATASETS = {
    "defect": dict(effect="local_defect", parameters={"position_m": 250.0, "depth_mm": 6.0},
                   speeds_kmh=(50, 60), duration_s=20.0, seed=13),
    "oor": dict(effect="wheel_oor", parameters={"eccentricity_mm": 1.0}, speeds_kmh=(40, 55, 70),
                duration_s=15.0, seed=11),
    "wander": dict(effect="wheel_oor", parameters={"eccentricity_mm": 1.0},
                   speeds_kmh=("wander:45", "wander:60"), duration_s=20.0, seed=14),
    "noise_only": dict(effect="none", speeds_kmh=("wander:40", "wander:55", "wander:70"), duration_s=25.0,
                       seed=21),
}


class Store:
    """Every synthetic field test simulated once, on first use."""

    def __init__(self, root: Path):
        self.root, self.made = root, {}

    def synth(self, name: str):
        if name not in self.made:
            kw = dict(DATASETS[name])
            self.made[name] = synthesize(kw.pop("effect"), kw.pop("parameters", None), out=self.root / name, **kw)
        return self.made[name]

    def folder(self, name: str) -> Path:
        return self.synth(name).measurement_folder


@pytest.fixture(scope="module")
def store(tmp_path_factory) -> Store:
    return Store(tmp_path_factory.mktemp("unexplained"))


def _changed(folder: Path, dst: Path, change_run=None, change_manifest=None) -> Path:
    """A copy of a data set with its runs (``Response -> Response``) or manifest changed."""
    m = read_measurement(folder)
    runs = [change_run(r) if change_run else r for r in m.runs]
    write_measurement(dst, runs, vehicle=m.vehicle, description=m.description)
    if change_manifest:
        manifest = yaml.safe_load((dst / "manifest.yaml").read_text())
        change_manifest(manifest)
        (dst / "manifest.yaml").write_text(yaml.safe_dump(manifest, sort_keys=False))
    return dst


def _summary(d) -> str:
    return (f"verdict {d.verdict.effect} {d.verdict.fit.parameters}, hold-out gap {d.before:.3f} -> {d.after:.3f} dB "
            f"(ratio {d.ratio:.3f}), track scale {d.track_scale:.3f}; "
            + "; ".join(f"{h.effect} {h.gap_after:.3f}{' (' + h.reason + ')' if h.reason else ''}"
                        for h in d.hypotheses))


# --------------------------------------------------------------------------------------
# data the model does not hold
# --------------------------------------------------------------------------------------
def machine_vibration(folder: Path) -> Path:
    """Three runs of a machine's vibration: broadband 6-16 Hz, as strong on the car body as
    on the bogies (no suspension isolates it), with tones at 9.7, 13.4 and 31 Hz that do not
    follow the speed, on a white sensor floor. No variant of the vehicle makes that."""
    rng = np.random.default_rng(5)
    sos = signal.butter(4, [6.0, 16.0], btype="band", fs=FS, output="sos")
    channels = ("carbody_front_z", "carbody_rear_z", "carbody_centre_z", "bogie_front_z", "bogie_rear_z")
    runs = []
    for k, v in enumerate((40.0, 55.0, 70.0)):
        n = int(25.0 * FS)
        t = np.arange(n) / FS
        data = {}
        for ch in channels:
            hum = 0.3 * signal.sosfilt(sos, rng.standard_normal(n)) / 0.22
            tones = sum(a * np.sin(2 * np.pi * f * t + rng.uniform(0, 2 * np.pi))
                        for f, a in ((9.7, 0.08), (13.4, 0.05), (31.0, 0.05)))
            data[ch] = hum + tones + np.sqrt(1e-5 * FS / 2) * rng.standard_normal(n)
        runs.append(Response(t, data, v, name=f"run_{v:g}kmh.csv", metadata={"start_position_m": 100.0 * k}))
    return write_measurement(folder, runs, vehicle="chongqing-l2", description="a machine's vibration")


def test_data_unrelated_to_the_model_are_unexplained(tmp_path):
    d = diagnose(machine_vibration(tmp_path / "machine"), confirm=False)
    print(_summary(d))
    j = d.to_dict()
    assert d.before >= UNEXPLAINED_GAP_DB
    assert j["verdict"] == {"effect": "unexplained", "parameters": {}}
    s = j["shrinkage"]
    assert s["after"] == s["before"] and s["ratio"] == 1.0
    assert {h["effect"] for h in j["hypotheses"]} >= {"none", "wheel_oor", "carbody_flexible_mode"}
    assert j["gap"]["peaks"], "gap still says where the difference lies"
    out = write_diagnosis(d, tmp_path / "out")
    report = (out / "report.md").read_text()
    assert "**unexplained**" in report and "does not describe the data" in report


# --------------------------------------------------------------------------------------
# a fit outside its physical range
# --------------------------------------------------------------------------------------
def test_a_defect_deeper_than_any_is_listed_with_its_reason_and_not_the_verdict(store, tmp_path):
    """The 6 mm dip's data set, every channel 9 times larger: the same field test with a
    54 mm dip (and a track 9 times rougher, still inside the track classes' range)."""
    def scaled(r):
        return Response(r.time, {k: 9.0 * v for k, v in r.channels.items()}, r.speed_kmh, name=r.name,
                        metadata=dict(r.metadata))

    d = diagnose(_changed(store.folder("defect"), tmp_path / "deep", scaled), confirm=False)
    print(_summary(d))
    defect = next(h for h in d.hypotheses if h.effect == "local_defect")
    assert abs(defect.fit.parameters["depth_mm"]) > MAX_DEPTH_MM
    assert "depth_mm" in defect.reason and "outside its physical range" in defect.reason
    assert d.verdict.effect != "local_defect"
    listed = next(h for h in d.to_dict()["hypotheses"] if h["effect"] == "local_defect")
    assert listed["reason"] == defect.reason


# --------------------------------------------------------------------------------------
# a negligible fit
# --------------------------------------------------------------------------------------
def test_no_effect_at_a_wandering_speed_names_no_polygon(store):
    d = diagnose(read_measurement(store.folder("noise_only")), confirm=False)
    print(_summary(d))
    assert d.verdict.effect == "none"
    polygon = next(h for h in d.hypotheses if h.effect == "wheel_polygon")
    if polygon.gap_after < 0.8 * d.before:
        assert polygon.reason and "below what the data resolve" in polygon.reason


# --------------------------------------------------------------------------------------
# runs without track positions
# --------------------------------------------------------------------------------------
def test_runs_without_positions_are_no_one_track(store, tmp_path):
    """The dip at 250 m, without ``start_position_m``: each run is a track of its own (its
    positions from its start), so no position is pooled over the two runs; a dip is
    placed on the run it is found in, judged there in sample."""
    truth = store.synth("defect").truth

    def no_positions(manifest):
        for run in manifest["runs"]:
            run.pop("start_position_m", None)

    d = diagnose(_changed(store.folder("defect"), tmp_path / "nopos", change_manifest=no_positions), confirm=False)
    print(_summary(d))
    fit = d.fit_of("local_defect")
    track = fit.detail["track"]
    assert track in {r["file"] for r in truth["runs"]}
    start = next(r["start_position_m"] for r in truth["runs"] if r["file"] == track)
    assert d.detection.track in {r["file"] for r in truth["runs"]} and len(d.detection.passes) <= 1
    if d.verdict.effect == "local_defect":
        assert d.in_sample
        assert fit.parameters["position_m"] == pytest.approx(250.0 - start, abs=2.0)
        assert {p.run for p in d.judgement.passages} == {track}


# --------------------------------------------------------------------------------------
# the band the data hold
# --------------------------------------------------------------------------------------
def _resampled(x: np.ndarray, source_hz: float) -> np.ndarray:
    """A channel brought to source_hz and back to FS, as a phone's recording is imported."""
    down = Fraction(source_hz / FS).limit_denominator(1000)
    y = signal.resample_poly(x, down.numerator, down.denominator,
                             window=anti_alias_filter(down.numerator, down.denominator))
    z = signal.resample_poly(y, down.denominator, down.numerator,
                             window=anti_alias_filter(down.denominator, down.numerator))
    return z[:x.size] if z.size >= x.size else np.concatenate([z, np.zeros(x.size - z.size)])


def test_an_upsampled_recording_keeps_its_noise_floor_and_its_band(store, tmp_path, monkeypatch):
    """The wheel out-of-round data set as a 50 Hz phone would have recorded it, resampled
    to 200 Hz: the noise floor comes from the band the data hold (20-22.5 Hz), not from
    the empty bins above it, where every floor fell to 1e-14."""
    def phone(r):
        return Response(r.time, {k: _resampled(v, 50.0) for k, v in r.channels.items()}, r.speed_kmh,
                        name=r.name, metadata=dict(r.metadata))

    folder = _changed(store.folder("oor"), tmp_path / "phone", phone)
    m = read_measurement(folder)
    for r in m.runs:
        r.metadata["source_sample_rate_hz"] = 50.0
    d = diagnose(m, confirm=False)
    print(_summary(d), d.noise_floor)
    band = d.to_dict()["band"]
    assert band["limited"]
    for b in band["runs"].values():
        assert b["held_hz"] == pytest.approx(SOURCE_SHARE * 50.0, abs=0.6)
        assert b["metric_hz"] == [0.5, 20.0] and b["noise_floor_hz"][1] == pytest.approx(b["held_hz"])
    assert min(d.noise_floor.values()) > 1e3 * NOISE_MIN
    assert d.verdict.effect == "wheel_oor"
    # the roll-off of the data's own spectrum limits the band without the source's rate too
    from monorail_exu.diagnosis.records import band as band_module

    alone = band_module.held_band(read_measurement(folder).runs[0], ["carbody_front_z", "bogie_front_z"])
    assert alone.source_sample_rate_hz is None and 20.0 < alone.top_hz < 25.0
    # the figure of the issue: with the band unlimited every noise floor falls to the floor
    monkeypatch.setattr(sys.modules["monorail_exu.diagnosis.diagnose"], "held_band",
                        lambda r, ch, where=None: band_module.HeldBand(r.name, None))
    unlimited = diagnose(read_measurement(folder), effects=("none",), confirm=False)
    print("unlimited noise floors", unlimited.noise_floor)
    assert max(unlimited.noise_floor.values()) <= 10 * NOISE_MIN


def test_a_band_below_20_hz_limits_the_metric_band(store, tmp_path):
    def phone(r):
        return Response(r.time, {k: _resampled(v, 30.0) for k, v in r.channels.items()}, r.speed_kmh,
                        name=r.name, metadata=dict(r.metadata))

    m = read_measurement(_changed(store.folder("oor"), tmp_path / "slow", phone))
    for r in m.runs:
        r.metadata["source_sample_rate_hz"] = 30.0
    d = diagnose(m, effects=("none", "wheel_oor"), confirm=False)
    print(_summary(d))
    for r in d.runs:
        assert r.grid.band_hz[-1] <= SOURCE_SHARE * 30.0 + 1e-9
    out = write_diagnosis(d, tmp_path / "out", report=False)
    table = np.genfromtxt(next((out / "spectra").glob("run_40kmh__*.csv")), delimiter=",", names=True)
    assert table["frequency_hz"][-1] <= SOURCE_SHARE * 30.0


# --------------------------------------------------------------------------------------
# input the diagnosis accepts: a speed sensor's dropout, a standstill, absurd values
# --------------------------------------------------------------------------------------
def test_a_speed_dropout_neither_blows_up_nor_moves_the_answer(store, tmp_path):
    """One sample of the speed column at 1e-3 km/h once cost 89 GiB, 8 times the time and
    moved the eccentricity from 3.24 to 4.24 mm: the run is cut at the dropout, the order
    tracking leaves it out, the answer stays."""
    clean = diagnose(read_measurement(store.folder("wander")), effects=("none", "wheel_oor"), confirm=False)

    def dropout(r):
        v = np.array(r.speed_samples_kmh)
        v[v.size // 2] = 1e-3
        return Response(r.time, r.channels, r.speed_kmh, name=r.name, metadata=dict(r.metadata),
                        speed_samples_kmh=v)

    glitch = diagnose(_changed(store.folder("wander"), tmp_path / "dropout", dropout),
                      effects=("none", "wheel_oor"), confirm=False)
    e0, e1 = (x.verdict.fit.parameters["eccentricity_mm"] for x in (clean, glitch))
    times = [x.timing_s.get("order tracking", 0.0) for x in (clean, glitch)]
    print(f"eccentricity {e0:.3f} mm clean, {e1:.3f} mm with the dropout; order tracking {times[0]:.1f} s, "
          f"{times[1]:.1f} s")
    assert glitch.verdict.effect == "wheel_oor"
    assert e1 == pytest.approx(e0, rel=0.15)
    for rec in glitch.runs:                              # each run cut at its dropout
        n = len(read_measurement(store.folder("wander")).runs[rec.run_index].time)
        assert not rec.t0_s * FS <= n // 2 < rec.t0_s * FS + rec.grid.n_samples


def test_a_run_ending_at_standstill_keeps_its_moving_part(store):
    """A run whose speed column ends in 5 s of standstill (speed 0, the sensors' noise
    alone): no record holds those samples, and the diagnosis of its moving part stands,
    the synthetic 1 mm eccentricity found within 0.15 mm (the run without its standstill:
    1.07 mm)."""
    m = read_measurement(store.folder("wander"))
    r = m.runs[1]
    n, extra = len(r.time), int(5 * FS)
    rng = np.random.default_rng(9)
    quiet = {k: np.concatenate([v, 0.01 * rng.standard_normal(extra)]) for k, v in r.channels.items()}
    speed = np.concatenate([r.speed_samples_kmh, np.zeros(extra)])
    m.runs[1] = Response(np.arange(n + extra) / FS, quiet, float(np.mean(speed)), name=r.name,
                         metadata=dict(r.metadata), speed_samples_kmh=speed)
    d = diagnose(m, effects=("none", "wheel_oor"), confirm=False)
    print(_summary(d), [x.name for x in d.runs], d.warnings)
    for rec in (x for x in d.runs if x.run == r.name):
        assert rec.t0_s * FS + rec.grid.n_samples <= n
    assert d.verdict.effect == "wheel_oor"
    assert abs(d.verdict.fit.parameters["eccentricity_mm"] - 1.0) < 0.15


def test_absurd_values_are_refused_by_the_reader_and_survived_by_diagnose(store, tmp_path, capsys):
    """1e308 in a channel and ``start_position_m: 1e300`` crashed ``diagnose``. A data set that
    holds them is refused by the reader with one line naming its file and the value (exit 2,
    nothing written); a measurement built in Python with them is diagnosed: the channel is
    ignored and the positions count from each run's start, both named in the report."""
    from monorail_exu.cli.main import main

    def absurd(r):
        channels = {k: np.array(v) for k, v in r.channels.items()}
        channels["bogie_front_z"][100] = 1e308
        return Response(r.time, channels, r.speed_kmh, name=r.name, metadata={"start_position_m": 1e300},
                        speed_samples_kmh=r.speed_samples_kmh)

    folder = store.folder("wander")
    m = read_measurement(folder)
    written = tmp_path / "absurd"
    write_measurement(written, [r for r in m.runs], vehicle=m.vehicle, description=m.description)
    run_file = written / m.runs[0].name
    lines = run_file.read_text().splitlines()
    h = next(i for i, x in enumerate(lines) if not x.startswith("#"))
    column = lines[h].split(",").index("bogie_front_z")
    cells = lines[h + 101].split(",")
    cells[column] = "1e308"
    lines[h + 101] = ",".join(cells)
    run_file.write_text("\n".join(lines) + "\n")
    out = tmp_path / "out"
    assert main(["diagnose", str(written), "--out", str(out), "--no-confirm"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and run_file.name in err[0] and "bogie_front_z" in err[0], err
    assert not out.exists()

    m.runs = [absurd(r) for r in m.runs]
    with pytest.warns(UserWarning) as warned:
        d = diagnose(m, effects=("none", "wheel_oor"), confirm=False)
    said = " ".join(str(w.message) for w in warned)
    assert "beyond any acceleration" in said and "beyond any track position" in said
    written_out = write_diagnosis(d, out)
    j = json.loads((written_out / "diagnosis.json").read_text())
    assert "bogie_front_z" not in j["noise_floor"]
    report = (written_out / "report.md").read_text()
    assert "1e+308" in report and "beyond any track position" in report
    shutil.rmtree(out)
