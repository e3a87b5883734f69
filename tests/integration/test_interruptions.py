"""Ctrl-C is an interruption everywhere, and an error in the solver is what it is.

Exudyn catches an exception raised in the Python pre-step (a KeyboardInterrupt from
Ctrl-C, a MemoryError, a bug) and reports a failed solve: Ctrl-C during ``run`` (or a
one-worker study) used to come out as "did not converge, try a smaller step", exit 1,
and the study went on with its next task. Now the pre-step's exception is re-raised
after the solve as what it is: Ctrl-C exits 130 with one line, nothing written, and a
study stops (finished tasks kept, no further task started).

The SIGINTs are real: sent to a command running in a subprocess once it has started
integrating (its ``--debug`` log names every run as it starts).
"""
from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import monorail_exu.model.builder as builder
from monorail_exu.cli.main import main
from monorail_exu.config.case import load_case
from monorail_exu.errors import SolverError
from monorail_exu.simulation.run import simulate_run
from tests.conftest import CASES, ROOT, write_study

SHORT = {"run.speeds_kmh": [60], "run.duration_s": 10, "run.run_in_s": 1}
STARTED = "steps of"   # the log line of a run whose integration starts


def interrupted_after_start(args: list[str], cwd: Path, runs_before_sigint: int = 1, wait_s: float = 1.0,
                            sig: int = signal.SIGINT):
    """Run the CLI in a subprocess, send ``sig`` (SIGINT) ``wait_s`` after its ``runs_before_sigint``-th
    run started integrating; return (exit status, stderr lines after the signal, runs started)."""
    env = {"PYTHONPATH": str(ROOT), "MPLBACKEND": "Agg", "PATH": "/usr/bin:/bin"}
    with subprocess.Popen([sys.executable, "-m", "monorail_exu.cli.main", "--debug", *args], cwd=cwd,
                          env=env, stderr=subprocess.PIPE, text=True) as proc:
        started = 0
        for line in proc.stderr:
            started += STARTED in line
            if started == runs_before_sigint:
                break
        time.sleep(wait_s)
        proc.send_signal(sig)
        rest = proc.stderr.read().splitlines()
        proc.wait(timeout=120)
    started += sum(STARTED in line for line in rest)
    return proc.returncode, [line for line in rest if not line.startswith(("debug:", "info:"))], started


def test_ctrl_c_during_run_exits_130_and_writes_nothing(tmp_path):
    (tmp_path / "proj").mkdir()
    case = (CASES / "chongqing_baseline.yaml").read_text()
    (tmp_path / "proj" / "case.yaml").write_text(case)
    code, err, started = interrupted_after_start(
        ["run", "proj/case.yaml", "--out", "out", "--quiet", "--set", "run.speeds_kmh=[60]",
         "--set", "run.duration_s=300", "--set", "run.run_in_s=1"], tmp_path)
    assert code == 130 and started == 1
    assert err == ["interrupted; nothing was written"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["proj"]   # no results, no staging folder


def test_sigterm_during_run_exits_143_and_writes_nothing(tmp_path):
    """A batch scheduler's stop (SIGTERM to the process) is an interruption as Ctrl-C is."""
    (tmp_path / "proj").mkdir()
    (tmp_path / "proj" / "case.yaml").write_text((CASES / "chongqing_baseline.yaml").read_text())
    code, err, started = interrupted_after_start(
        ["run", "proj/case.yaml", "--out", "out", "--quiet", "--set", "run.speeds_kmh=[60]",
         "--set", "run.duration_s=300", "--set", "run.run_in_s=1"], tmp_path, sig=signal.SIGTERM)
    assert code == 143 and started == 1
    assert err == ["interrupted; nothing was written"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["proj"]


#: Four tasks of 300 s records: long enough to be interrupted inside the first.
LONG_STUDY = f"""\
format: monorail-study/1
name: long
base: {CASES / "chongqing_oor.yaml"}
changes: {{run.duration_s: 300, run.run_in_s: 1}}
speeds_kmh: [40, 50, 60, 70]
"""


def test_ctrl_c_stops_a_one_worker_study(tmp_path):
    path = write_study(tmp_path, LONG_STUDY)
    code, err, started = interrupted_after_start(["study", str(path), "--out", "out", "--workers", "1",
                                                  "--quiet"], tmp_path)
    assert code == 130
    assert started == 1                                   # no task started after the interruption
    assert len(err) == 1 and err[0].startswith(f"interrupted; finished tasks are kept in {Path('out') / 'tasks'}")
    assert not (tmp_path / "out" / "study.csv").exists()
    assert list((tmp_path / "out" / "tasks").iterdir()) == []   # the interrupted task is not a failed one


def test_ctrl_c_stops_a_study_on_a_pool(tmp_path):
    path = write_study(tmp_path, LONG_STUDY)
    start = time.monotonic()
    code, err, _ = interrupted_after_start(["study", str(path), "--out", "out", "--workers", "2", "--quiet"],
                                           tmp_path)
    assert code == 130 and time.monotonic() - start < 300
    assert len(err) == 1 and err[0].startswith("interrupted; finished tasks are kept in")
    assert not list((tmp_path / "out" / "tasks").iterdir())


def test_sigterm_stops_a_study_on_a_pool_and_its_workers(tmp_path):
    """SIGTERM to the study's main process alone (as a scheduler sends it, not to the process
    group as a terminal's Ctrl-C): exit 143, the finished tasks kept, no worker left running."""
    import os

    path = write_study(tmp_path, LONG_STUDY)
    start = time.monotonic()
    code, err, _ = interrupted_after_start(["study", str(path), "--out", "out", "--workers", "2", "--quiet"],
                                           tmp_path, sig=signal.SIGTERM)
    assert code == 143 and time.monotonic() - start < 300
    assert len(err) == 1 and err[0].startswith("interrupted; finished tasks are kept in")
    assert not list((tmp_path / "out" / "tasks").iterdir())
    time.sleep(1.0)
    mine = []
    for proc in Path("/proc").iterdir():
        try:
            if proc.name.isdigit() and str(path) in (proc / "cmdline").read_text().replace("\0", " "):
                mine.append(proc.name)
        except OSError:
            continue
    assert mine == [], f"workers still running: {mine} (this process {os.getpid()})"


# -- an exception in the pre-step is raised as what it is ------------------------------------------------
@pytest.fixture
def pre_step_raising(monkeypatch):
    """Make the tyres' per-step kernel raise ``error`` on its 200th call (0.4 s into the run)."""
    def arm(error: BaseException):
        real = builder.tyre_step
        calls = [0]

        def step(*args):
            calls[0] += 1
            if calls[0] == 200:
                raise error
            return real(*args)

        monkeypatch.setattr(builder, "tyre_step", step)
    return arm


@pytest.mark.parametrize("error", [KeyboardInterrupt(), MemoryError("out of memory"),
                                   ZeroDivisionError("a bug")], ids=lambda e: type(e).__name__)
def test_a_pre_step_exception_is_raised_as_what_it_is(pre_step_raising, error):
    case = load_case(CASES / "chongqing_oor.yaml", SHORT)
    pre_step_raising(error)
    with pytest.raises(type(error)) as info:
        simulate_run(case, 60.0)
    assert info.value is error and not isinstance(info.value, SolverError)


def test_ctrl_c_inside_a_bound_call_is_an_interruption(pre_step_raising):
    # a SIGINT met while Python waits in an Exudyn call surfaces as pybind's SystemError
    try:
        raise KeyboardInterrupt
    except KeyboardInterrupt:
        try:
            raise SystemError("<built-in method GetODE2Coordinates> returned a result with an exception set")
        except SystemError as wrapped:
            error = wrapped
    case = load_case(CASES / "chongqing_oor.yaml", SHORT)
    pre_step_raising(error)
    with pytest.raises(KeyboardInterrupt):
        simulate_run(case, 60.0)


def test_a_pre_step_interruption_through_the_command_line(pre_step_raising, tmp_path, capsys):
    pre_step_raising(KeyboardInterrupt())
    out = tmp_path / "out"
    args = ["run", str(CASES / "chongqing_oor.yaml"), "--out", str(out), "--quiet",
            "--set", "run.speeds_kmh=[60]", "--set", "run.duration_s=10", "--set", "run.run_in_s=1"]
    assert main(args) == 130
    assert capsys.readouterr().err.strip().splitlines() == ["interrupted; nothing was written"]
    assert not out.exists() and list(tmp_path.iterdir()) == []
