"""The command line: every case runs in smoke mode; bad input exits 2 and writes nothing."""
import json

import pytest
import yaml

from monorail_exu.cli.main import main
from monorail_exu.config.vehicle import known_vehicles
from monorail_exu.files.measurement import read_measurement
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
    assert run["real_time_factor"] > 0 and run["solver_wall_s"] > 0
    assert {"rms", "dominant_frequency_hz", "iso2631_weighted_rms"} <= set(run["channels"]["carbody_front_z"])
    assert "carbody_front" in run["en12299_nmv"]
    assert "sperling" in run["channels"]["carbody_front_z"]
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]   # no staging left over


def test_bad_case_exit_2_one_line_no_results(tmp_path, capsys):
    out = tmp_path / "out"
    code = main(["run", str(CASES / "chongqing_oor.yaml"), "--out", str(out), "--set", "run.duraton_s=20"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert err == [f"error: {CASES / 'chongqing_oor.yaml'}: run.duraton_s: unknown key 'duraton_s' "
                   "(did you mean 'duration_s'?)"]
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


def test_solver_failure_leaves_nothing(tmp_path, capsys, monkeypatch):
    import exudyn

    monkeypatch.setattr(exudyn, "SolveDynamic", lambda *a, **k: False)
    out = tmp_path / "out"
    code = main(["run", str(CASES / "chongqing_baseline.yaml"), "--out", str(out)] + SMOKE)
    err = capsys.readouterr().err
    assert code == 1
    assert "time integration did not converge at t =" in err and "try a smaller solver.step_s" in err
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
