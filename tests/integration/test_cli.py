"""The command line: every case runs in smoke mode; bad input exits 2 and writes nothing."""
import json

import pytest
import yaml

from monorail_exu.cli.main import main
from monorail_exu.config.vehicle import known_vehicles
from monorail_exu.files.measurement import read_measurement
from monorail_exu.files.provenance import provenance
from tests.conftest import CASES

SMOKE = ["--set", "run.duration_s=10", "--set", "run.run_in_s=1", "--quiet"]


@pytest.mark.parametrize("case", sorted(p.name for p in CASES.glob("*.yaml")))
def test_every_case_runs_in_smoke_mode(case, tmp_path):
    data = yaml.safe_load((CASES / case).read_text())
    first = data["run"]["speeds_kmh"][0]
    out = tmp_path / "out"
    assert main(["run", str(CASES / case), "--out", str(out), "--set", f"run.speeds_kmh=[{first}]"] + SMOKE) == 0
    files = {p.name for p in out.iterdir()}
    assert {"manifest.yaml", "case.resolved.yaml", "metrics.json", "plots", "forces"} <= files
    data_set = read_measurement(out)          # a simulated result is a valid measured data set
    assert len(data_set.runs) == 1 and data_set.runs[0].duration_s == pytest.approx(10.0)
    metrics = json.loads((out / "metrics.json").read_text())
    run = next(iter(metrics["runs"].values()))
    timing = json.loads((out / "timings.json").read_text())["runs"][next(iter(metrics["runs"]))]
    assert timing["real_time_factor"] > 0 and timing["solver_wall_s"] > 0
    assert "real_time_factor" not in run and "solver_wall_s" not in run   # metrics.json: the vehicle only
    car = "car1_" if data.get("train") else ""   # a train's channels are its cars' (car<k>_)
    assert {"rms", "dominant_frequency_hz", "iso2631_weighted_rms"} <= set(run["channels"][f"{car}carbody_front_z"])
    assert f"{car}carbody_front" in run["en12299_nmv"]
    assert "sperling" in run["channels"][f"{car}carbody_front_z"]
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]   # no staging left over


def test_bad_case_exit_2_one_line_no_results(tmp_path, capsys):
    out = tmp_path / "out"
    code = main(["run", str(CASES / "chongqing_oor.yaml"), "--out", str(out), "--set", "run.duraton_s=20"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert err == ["error: --set run.duraton_s=20: unknown key 'duraton_s' (did you mean 'duration_s'?)"]
    assert not out.exists()


def test_non_empty_results_folder_refused_unless_force(tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    (out / "keep.txt").write_text("x")
    args = ["run", str(CASES / "chongqing_baseline.yaml"), "--out", str(out), "--set", "run.speeds_kmh=[60]"] + SMOKE
    assert main(args) == 2
    assert "folder is not empty (use --force to replace it)" in capsys.readouterr().err
    assert (out / "keep.txt").exists()
    assert main(args + ["--force"]) == 0
    assert not (out / "keep.txt").exists() and (out / "metrics.json").exists()


def test_empty_results_folder_is_fine(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    args = ["run", str(CASES / "chongqing_baseline.yaml"), "--out", str(out), "--set", "run.speeds_kmh=[60]"] + SMOKE
    assert main(args) == 0
    first = (out / "metrics.json").read_bytes()
    # a rerun replaces the folder and writes metrics.json byte for byte again (wall times: timings.json)
    assert main(args + ["--force"]) == 0
    assert (out / "metrics.json").read_bytes() == first
    assert (out / "timings.json").is_file() and [p.name for p in tmp_path.iterdir()] == ["out"]


def test_every_output_of_a_run_carries_its_provenance(tmp_path):
    """metrics.json, manifest.yaml and case.resolved.yaml: versions and commit, no date (a rerun writes
    them byte for byte again); timings.json: the same record with the date."""
    out = tmp_path / "out"
    args = ["run", str(CASES / "chongqing_baseline.yaml"), "--out", str(out), "--set", "run.speeds_kmh=[60]"] + SMOKE
    assert main(args) == 0
    stable = provenance(dated=False)
    assert json.loads((out / "metrics.json").read_text())["provenance"] == stable
    assert yaml.safe_load((out / "manifest.yaml").read_text())["provenance"] == stable
    assert yaml.safe_load((out / "case.resolved.yaml").read_text())["provenance"] == stable
    dated = json.loads((out / "timings.json").read_text())["provenance"]
    assert {k: v for k, v in dated.items() if k != "date"} == stable and dated["date"].endswith("Z")
    assert read_measurement(out).manifest["provenance"] == stable      # the data set still reads


def _failing_solve(fail_at_s: float):
    """A SolveDynamic that integrates up to ``fail_at_s`` and then fails the way Exudyn does:
    its banner printed through Exudyn's console, then False."""
    import exudyn

    real = exudyn.SolveDynamic

    def solve(mbs, ss, **kwargs):
        if fail_at_s > 0:
            h = ss.timeIntegration.endTime / ss.timeIntegration.numberOfSteps
            ss.timeIntegration.numberOfSteps = int(round(fail_at_s / h))
            ss.timeIntegration.endTime = ss.timeIntegration.numberOfSteps * h
            real(mbs, ss, **kwargs)
        exudyn.Print("\n******************************\nDYNAMIC SOLVER FAILED:\n"
                     "  use showHints=True to show helpful information\n******************************\n")
        return False

    return solve


@pytest.mark.parametrize("fail_at_s, where", [
    (0.0, ", in the run-in (run.run_in_s = 1 s);"),
    (3.0, ", 2.000 s into the record (after run.run_in_s = 1 s);"),
])
def test_solver_failure_leaves_nothing(tmp_path, capfd, monkeypatch, fail_at_s, where):
    import exudyn

    monkeypatch.setattr(exudyn, "SolveDynamic", _failing_solve(fail_at_s))
    out = tmp_path / "out"
    code = main(["run", str(CASES / "chongqing_baseline.yaml"), "--out", str(out)] + SMOKE)
    captured = capfd.readouterr()
    err = captured.err.strip().splitlines()
    assert code == 1
    assert len(err) == 1 and err[0].startswith("error: time integration did not converge at t = ")
    assert "try a looser solver.newton_tolerance" in err[0] and where in err[0]
    assert "smaller solver.step_s or newton: full did not help" in err[0]    # measured: they do not
    assert "SOLVER FAILED" not in captured.out + captured.err and captured.out == ""   # no Exudyn banner
    assert not out.exists() and not list(tmp_path.iterdir())


def test_validate_dispatches_on_format(tmp_path, capsys):
    assert main(["validate", str(CASES / "chongqing_oor.yaml")]) == 0
    assert main(["validate", str(known_vehicles()["chongqing-l2"])]) == 0
    profile = tmp_path / "profile.csv"
    profile.write_text("position_m,elevation_m\n0,0\n1,0.001\n2,0.0\n")
    assert main(["validate", str(profile)]) == 0
    profile.write_text("position_m,elevation_m\n0,0\n1,0.001\n0.5,0.0\n")
    assert main(["validate", str(profile)]) == 2
    assert "line 4" in capsys.readouterr().err
    bad = tmp_path / "x.yaml"
    bad.write_text("format: monorail-nothing/1\n")
    assert main(["validate", str(bad)]) == 2
    assert "unknown file kind" in capsys.readouterr().err


def _refused(argv, capsys, *, must_contain) -> str:
    """Run the command line; it must exit 2 with one line on stderr containing ``must_contain``."""
    code = main(argv)
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1, err
    assert err[0].startswith("error: ") and must_contain in err[0], err
    return err[0]


def _case_file(tmp_path, text: str | bytes):
    path = tmp_path / "case.yaml"
    path.write_bytes(text if isinstance(text, bytes) else text.encode())
    return path


BASE = "format: monorail-case/1\nrun:\n  speeds_kmh: [60]\n"


@pytest.mark.parametrize("value, message", [
    ("1e9", "run.duration_s: 1e+09 s after a run-in of 6 s needs 5e+11 solver steps of 0.002 s and 2e+11 output "
            "samples at 200 Hz per speed, more than fit the memory budget of 4 GiB (at 2.5 kB a step and 1.5 kB a "
            "sample)"),
    (".inf", "run.duration_s: Input should be a finite number (got inf)"),
    (".nan", "run.duration_s: Input should be a finite number (got nan)"),
])
def test_endless_or_non_finite_record_refused_by_run_and_validate(tmp_path, capsys, value, message):
    case = _case_file(tmp_path, BASE + f"  duration_s: {value}\n")
    out = tmp_path / "out"
    line = _refused(["run", str(case), "--out", str(out), "--quiet"], capsys, must_contain=message)
    assert line.startswith(f"error: {case}: ")
    assert _refused(["validate", str(case)], capsys, must_contain=message) == line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["case.yaml"]


def test_non_finite_numbers_refused_everywhere_in_a_case(tmp_path, capsys):
    case = _case_file(tmp_path, BASE + "track:\n  start_position_m: -.inf\nscale:\n  car_body.mass: .nan\n")
    code = main(["validate", str(case)])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert sorted(err) == [f"error: {case}: scale.car_body.mass: Input should be a finite number (got nan)",
                           f"error: {case}: track.start_position_m: Input should be a finite number (got -inf)"]


def test_non_utf8_case_file_refused(tmp_path, capsys):
    case = _case_file(tmp_path, BASE.encode() + b"description: caf\xe9\n")
    for argv in (["run", str(case), "--out", str(tmp_path / "out")], ["validate", str(case)]):
        line = _refused(argv, capsys, must_contain=f"{case}: line 4: not UTF-8 text")
        assert line == f"error: {case}: line 4: not UTF-8 text (invalid continuation byte)"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["case.yaml"]


@pytest.mark.parametrize("text, line", [
    (BASE + "  speeds_kmh: [70]\n", "line 4, column 3: duplicate key 'speeds_kmh' (first given on line 3)"),
    (BASE + "run:\n  duration_s: 20\n", "line 4, column 1: duplicate key 'run' (first given on line 2)"),
])
def test_duplicate_yaml_keys_refused(tmp_path, capsys, text, line):
    case = _case_file(tmp_path, text)
    for argv in (["run", str(case), "--out", str(tmp_path / "out")], ["validate", str(case)]):
        assert _refused(argv, capsys, must_contain=line) == f"error: {case}: {line}"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["case.yaml"]


def test_output_folder_under_a_file_refused_before_the_run(tmp_path, capsys, monkeypatch):
    import monorail_exu.simulation.run as run_module

    def never(*a, **k):
        raise AssertionError("simulated although the output cannot be written")

    monkeypatch.setattr(run_module, "simulate_run", never)
    blocker = tmp_path / "a_file"
    blocker.write_text("x")
    out = blocker / "results"
    line = _refused(["run", str(CASES / "chongqing_baseline.yaml"), "--out", str(out)] + SMOKE, capsys,
                    must_contain="cannot create the folder")
    assert line == f"error: {out}: cannot create the folder: {blocker} is a file, not a folder"
    assert _refused(["run", str(CASES / "chongqing_baseline.yaml"), "--out", str(blocker)] + SMOKE, capsys,
                    must_contain="exists and is not a folder")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a_file"] and blocker.read_text() == "x"


def test_validate_reads_the_measured_profile_as_run_does(tmp_path, capsys):
    profile = tmp_path / "profile.csv"
    profile.write_text("position_m,elevation_m\n0,0\n10,0.001\n20,0.0\n")    # 20 m: too short for a run
    case = _case_file(tmp_path, BASE + "  duration_s: 10\n  run_in_s: 1\ntrack:\n  profile_csv: profile.csv\n")
    line = _refused(["validate", str(case)], capsys, must_contain="covers 0..20 m")
    assert _refused(["run", str(case), "--out", str(tmp_path / "out"), "--quiet"], capsys,
                    must_contain="covers 0..20 m") == line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["case.yaml", "profile.csv"]


def test_manifest_pointing_outside_the_data_set_refused(tmp_path, capsys):
    from monorail_exu.diagnosis.synth import base_case_dict, synthesize

    data = tmp_path / "set"
    base = base_case_dict()
    base["run"]["run_in_s"] = 1.0
    synthesize("none", speeds_kmh=(60,), duration_s=10.0, out=data, base_case=base)
    (data / "run_60kmh.csv").rename(tmp_path / "run_60kmh.csv")
    manifest = data / "manifest.yaml"
    manifest.write_text(manifest.read_text().replace("file: run_60kmh.csv", "file: ../run_60kmh.csv"))
    message = "manifest.yaml: runs[0].file: '../run_60kmh.csv' is not a path inside the data-set folder"
    assert _refused(["validate", str(data)], capsys, must_contain=message)
    out = tmp_path / "diagnosis"
    assert _refused(["diagnose", str(data), "--out", str(out)], capsys, must_contain=message)
    assert not out.exists()


def test_toolkit_warnings_reach_stderr_as_one_line(capsys):
    import logging

    from monorail_exu.cli.main import show_toolkit_log

    show_toolkit_log()
    logging.getLogger("monorail_exu.files.measurement_reader").warning("run.csv: column 'x' ignored\nsecond line")
    logging.getLogger("monorail_exu.simulation.run").info("not shown")
    assert capsys.readouterr().err == "warning: run.csv: column 'x' ignored; second line\n"
    stages = logging.getLogger("monorail_exu.paper.reproduce")
    level = stages.level
    stages.setLevel(logging.INFO)   # a command that reports its stages
    try:
        stages.info("synthetic field test")
        stages.debug("not shown")
    finally:
        stages.setLevel(level)
    assert capsys.readouterr().err == "info: synthetic field test\n"


def test_synth_truth_under_a_file_refused_before_the_data_set_is_made(tmp_path, capsys):
    blocker = tmp_path / "a_file"
    blocker.write_text("x")
    out = tmp_path / "set"
    truth = blocker / "truth.yaml"
    line = _refused(["synth", "--effect", "none", "--out", str(out), "--truth", str(truth), "--quiet"], capsys,
                    must_contain="is a file, not a folder")
    assert line == f"error: {truth}: cannot create the file: {blocker} is a file, not a folder"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a_file"]


def test_progress_bar_only_on_a_terminal(monkeypatch):
    import io
    import sys

    from monorail_exu.simulation.run import progress_bar

    class Terminal(io.StringIO):
        def isatty(self):
            return True

    class Pipe(io.StringIO):
        def isatty(self):
            return False

    for stream, shown in ((Terminal(), True), (Pipe(), False)):
        monkeypatch.setattr(sys, "stderr", stream)
        with progress_bar(10.0, "case", enabled=True) as bar:
            bar.update(5)
        assert bool(stream.getvalue()) is shown
        before = stream.getvalue()
        with progress_bar(10.0, "case", enabled=False) as bar:   # --quiet
            bar.update(5)
        assert stream.getvalue() == before
