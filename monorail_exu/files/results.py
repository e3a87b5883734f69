"""Results folders: created whole or not at all.

Everything a command writes goes into a hidden temporary folder beside the target;
only when all files are complete is it moved into place. An interrupted or failed
run therefore never leaves half-written results.
"""
from __future__ import annotations

import json
import os
import shutil
import tempfile
from contextlib import contextmanager
from pathlib import Path

import yaml

from monorail_exu.errors import CaseError


def check_target(out: Path, force: bool) -> None:
    """Refuse a non-empty target folder unless ``force``."""
    if out.exists():
        if not out.is_dir():
            raise CaseError(f"{out}: exists and is not a folder")
        if any(out.iterdir()) and not force:
            raise CaseError(f"{out}: folder is not empty (use --force to replace it)")


@contextmanager
def staged_folder(out: Path, force: bool = False):
    """Yield a temporary folder that replaces ``out`` when the block succeeds."""
    out = Path(out)
    check_target(out, force)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.partial-", dir=out.parent))
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o777 & ~umask)   # mkdtemp makes it private; a results folder is not
    try:
        yield tmp
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    if out.exists():
        shutil.rmtree(out)
    os.replace(tmp, out)


def write_json(path: Path, data) -> None:
    path.write_text(json.dumps(data, indent=2, sort_keys=False) + "\n", encoding="utf-8")


def write_yaml(path: Path, data) -> None:
    path.write_text(yaml.safe_dump(data, sort_keys=False, allow_unicode=True), encoding="utf-8")
