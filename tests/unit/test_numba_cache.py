"""numba's cache folder: next to the source where the package folder is writable, else the user cache folder."""
import os

import numba

from monorail_exu.model import jit


def test_read_only_package_folder_sends_the_cache_to_the_user_cache_folder(tmp_path, monkeypatch):
    not_a_folder = tmp_path / "package"
    not_a_folder.write_text("")   # nothing can be created in it, as in a read-only install
    try:
        with monkeypatch.context() as m:
            m.setenv("NUMBA_CACHE_DIR", "")   # unset to numba and to the toolkit; undone on leaving
            m.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
            assert not jit.folder_writable(not_a_folder)
            chosen = jit.choose_cache_folder(not_a_folder)
            assert chosen == str(tmp_path / "cache" / "monorail-exu" / "numba") == os.environ["NUMBA_CACHE_DIR"]
            assert numba.core.config.CACHE_DIR == chosen
    finally:
        numba.core.config.reload_config()
    assert numba.core.config.CACHE_DIR != chosen


def test_writable_package_folder_or_a_set_cache_dir_is_left_alone(tmp_path, monkeypatch):
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    assert jit.folder_writable(tmp_path)
    assert jit.choose_cache_folder(tmp_path) is None and "NUMBA_CACHE_DIR" not in os.environ
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "mine"))
    assert jit.choose_cache_folder(tmp_path / "missing" / "deeper") is None
    assert os.environ["NUMBA_CACHE_DIR"] == str(tmp_path / "mine")
