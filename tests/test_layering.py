"""House rule 1: the pure core imports no CLI, I/O, plotting or viewer code."""

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "src" / "topobench_sim"
PURE = ["scoring", "ambiguity", "records.py"]
FORBIDDEN = ("topobench_sim.io", "topobench_sim.cli", "topobench_sim.report", "topobench_sim.viz",
             "matplotlib", "rerun", "argparse")


def _imports(path: Path) -> set[str]:
    names = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
    return names


@pytest.mark.parametrize("part", PURE)
def test_pure_core_imports(part):
    target = PACKAGE / part
    files = [target] if target.is_file() else sorted(target.rglob("*.py"))
    assert files
    for f in files:
        bad = [m for m in _imports(f) if m.startswith(FORBIDDEN)]
        assert not bad, f"{f.relative_to(PACKAGE)} imports {bad}"
