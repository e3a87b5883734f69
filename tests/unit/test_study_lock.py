"""One study per folder at a time.

Two studies started into one folder used to both "succeed", with their files mixed. A
running study now holds ``DIR/.lock`` (``fcntl.flock``): a second one is refused with one
line, exit status 2, before it writes anything; a study that was killed leaves no lock
behind (the kernel releases it). No simulation runs: the second study is refused first.
"""
from __future__ import annotations

import os
import signal

from monorail_exu.cli.main import main
from monorail_exu.studies.folder import lock_study_folder
from tests.conftest import TINY_STUDY, write_study


def _holding_child(out) -> int:
    """A forked process that takes the study folder's lock and waits; its pid."""
    read, written = os.pipe()
    pid = os.fork()
    if pid == 0:   # pragma: no cover - the child
        try:
            lock_study_folder(out)
            os.write(written, b"locked")
            signal.pause()
        finally:
            os._exit(0)
    os.close(written)
    assert os.read(read, 16) == b"locked"
    os.close(read)
    return pid


def test_a_second_study_into_a_running_study_s_folder_is_refused(tmp_path, capsys):
    path = write_study(tmp_path, TINY_STUDY)
    out = tmp_path / "out"
    pid = _holding_child(out)
    try:
        before = sorted(p.name for p in out.iterdir())
        assert main(["study", str(path), "--out", str(out), "--quiet"]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert err == [f"error: --out {out}: another study is running into this folder (process {pid}); "
                       f"wait for it or choose another --out"]
        assert sorted(p.name for p in out.iterdir()) == before == [".lock"]   # nothing written
    finally:
        os.kill(pid, signal.SIGKILL)
        os.waitpid(pid, 0)
    # the holder killed: its lock went with it, the folder can be used at once
    lock = lock_study_folder(out)
    assert (out / ".lock").read_text() == f"process {os.getpid()}\n"
    lock.release()


def test_a_results_folder_is_told_by_its_marker_s_name_whatever_the_marker_holds(tmp_path):
    """The marker ``study.resolved.yaml`` is read for its study's name from its first 4 KiB only:
    a marker of another study is refused with one line, however large or hostile the rest (here
    a 20 MB alias bomb after the name line, which a full YAML read would take minutes and
    gigabytes over), and a marker whose head names no study leaves the folder to be reused."""
    import time

    import pytest

    from monorail_exu.errors import CaseError
    from monorail_exu.studies.folder import RESOLVED, check_study_folder, study_name_of
    from monorail_exu.studies.spec import load_study

    study = load_study(write_study(tmp_path, TINY_STUDY))
    out = tmp_path / "out"
    out.mkdir()
    bomb = "n0: &n0 [" + ",".join(["x"] * 10) + "]\n" + "".join(
        f"n{i}: &n{i} [" + ",".join([f"*n{i - 1}"] * 10) + "]\n" for i in range(1, 40))   # 10^40 nodes
    filler = "# " + "x" * 1000 + "\n"
    (out / RESOLVED).write_text("format: monorail-study/1\nname: someone_else\n" + bomb + filler * 20_000)
    assert (out / RESOLVED).stat().st_size > 20e6
    start = time.monotonic()
    assert study_name_of(out / RESOLVED) == "someone_else"
    with pytest.raises(CaseError, match=f"holds the results of study 'someone_else', not '{study.name}'"):
        check_study_folder(out, study)
    assert time.monotonic() - start < 1.0
    (out / RESOLVED).write_text("format: monorail-study/1\n" + filler * 10 + f"name: {study.name}\n")
    assert study_name_of(out / RESOLVED) is None
    check_study_folder(out, study)
