"""Every repository path that the README and the manual (docs/) name exists: a claim the code keeps.

A path is a back-quoted token with a slash that starts at one of the repository's top folders
(``monorail_exu/``, ``cases/``, ``tests/``, ``benchmarks/``, ``docs/``, ``examples/``,
``results/``) or names a module from inside the package (``diagnosis/orders.py``,
``analysis/unloading.py``). Tokens with placeholders (``<v>``, ``*``, ``{...}``, ``$``, ``=``)
are patterns, not paths, and are skipped; so are paths a command writes into a results folder
the user chooses (``DIR/...``, ``plots/...``), which start at no top folder, and absolute paths
of the user's machine (``/dev/zero``).
"""
from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
TOPS = ("monorail_exu/", "cases/", "tests/", "benchmarks/", "docs/", "examples/", "results/paper/",
        "results/curve_speed/", "results/guideway_speed/")
#: The README, every page of the manual (docs/, its generated gallery pages left out) and the study's README.
DOCUMENTS = [ROOT / "README.md",
             *sorted(p for p in (ROOT / "docs").rglob("*.md") if "generated" not in p.relative_to(ROOT / "docs").parts),
             ROOT / "results" / "paper" / "README.md"]
PLACEHOLDER = re.compile(r"[<>*{}$=]")
#: What the manual's build writes (ignored by git): named, never committed.
BUILD_OUTPUTS = ("docs/generated",)
MODULE_PATH = re.compile(r"\.py(:|$)")


def named_paths(text: str) -> set[str]:
    """The repository paths a Markdown text names in back quotes (trailing punctuation dropped)."""
    found = set()
    for token in re.findall(r"`([^`\s]+)`", text):
        token = token.rstrip("/.,:;)")
        if "/" not in token or token.startswith(("/", "~")) or PLACEHOLDER.search(token) or "://" in token:
            continue
        token = token.split(":")[0]   # `model/from_case.py: model_for_case`
        if token.startswith(BUILD_OUTPUTS):
            continue
        if token.startswith(TOPS):
            found.add(token)
        elif (ROOT / "monorail_exu" / token.split("/")[0]).is_dir():
            found.add("monorail_exu/" + token)   # a module named from inside the package
    return found


def exists(path: str) -> bool:
    """A file, a folder, or a module named without its ``.py``."""
    p = ROOT / path
    return p.exists() or p.with_suffix(".py").exists() or (ROOT / (path + ".py")).exists()


def test_the_documents_name_paths():
    assert len(named_paths((ROOT / "README.md").read_text(encoding="utf-8"))) >= 5
    assert len(set().union(*(named_paths(d.read_text(encoding="utf-8")) for d in DOCUMENTS))) > 60
    assert ROOT / "docs" / "theory" / "curves.md" in DOCUMENTS


@pytest.mark.parametrize("document", DOCUMENTS, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_named_path_exists(document):
    here = document.parent   # results/paper/README.md names its own files relative to itself
    missing = sorted(p for p in named_paths(document.read_text(encoding="utf-8"))
                     if not exists(p) and not (here / p.removeprefix("monorail_exu/")).exists())
    assert missing == [], f"{document.relative_to(ROOT)} names paths that are not in the repository: {missing}"


def test_a_missing_path_is_caught():
    assert named_paths("see `analysis/no_such_module.py` and `cases/none.yaml`") == {
        "monorail_exu/analysis/no_such_module.py", "cases/none.yaml"}
    assert not exists("monorail_exu/analysis/no_such_module.py")
    assert named_paths("`validate /dev/zero` reads `/proc/self/status`") == set()
    assert exists("monorail_exu/analysis/spectra.py") and exists("monorail_exu/analysis/spectra")
