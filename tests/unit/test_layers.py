"""The package's layers: Exudyn is imported in monorail_exu/model/ only."""
import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[2] / "monorail_exu"


def _imports(path: Path) -> set[str]:
    out = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            out.add(node.module)
    return out


def test_exudyn_is_imported_in_the_model_layer_only():
    users = sorted(str(p.relative_to(PACKAGE)) for p in PACKAGE.rglob("*.py")
                   if any(m == "exudyn" or m.startswith("exudyn.") for m in _imports(p)))
    assert users, "no module imports exudyn: the scan found nothing"
    assert [u for u in users if not u.startswith("model/")] == []
