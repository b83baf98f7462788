"""The package's shape, checked from its source: the pure core imports no CLI, I/O, plotting or
viewer code (house rule 1); no module imports itself back through others; functions stay short."""

import ast
import sys
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "src" / "topobench_sim"
PURE = ["scoring", "ambiguity", "records.py", "mappers", "routes", "world/geometry.py", "world/geodesic.py",
        "world/layouts.py"]
FORBIDDEN = ("topobench_sim.io", "topobench_sim.cli", "topobench_sim.commands", "topobench_sim.report",
             "topobench_sim.viz", "topobench_sim.evaluation", "topobench_sim.generate", "matplotlib", "rerun", "argparse")
MAX_FUNCTION_LINES = 60  # longer only with a comment saying why (`# long: …` on the def line)


def _imports(path: Path) -> set[str]:
    """Every module a file imports, at the top or inside functions, resolved to dotted names."""
    names = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module)
            names |= {f"{node.module}.{a.name}" for a in node.names}
    return names


def _module(path: Path) -> str:
    rel = path.relative_to(PACKAGE.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _graph() -> dict[str, set[str]]:
    files = {_module(p): p for p in PACKAGE.rglob("*.py")}
    return {m: {n for n in _imports(p) if n in files and n != m} for m, p in files.items()}


@pytest.mark.parametrize("part", PURE)
def test_pure_core_imports(part):
    target = PACKAGE / part
    files = [target] if target.is_file() else sorted(target.rglob("*.py"))
    assert files
    for f in files:
        bad = [m for m in _imports(f) if m.startswith(FORBIDDEN)]
        assert not bad, f"{f.relative_to(PACKAGE)} imports {bad}"


def test_no_import_cycle_anywhere_in_the_package():
    # Function-level imports count too: a cycle hidden inside a function is still a cycle.
    graph = _graph()
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(m: str) -> None:
        state[m] = 1
        stack.append(m)
        for n in sorted(graph[m]):
            if state.get(n) == 1:
                cycle = stack[stack.index(n):] + [n]
                pytest.fail("import cycle: " + " → ".join(cycle))
            if n not in state:
                visit(n)
        stack.pop()
        state[m] = 2

    for m in sorted(graph):
        if m not in state:
            visit(m)


def test_the_checker_finds_a_cycle(tmp_path, monkeypatch):
    # The cycle test above must be able to fail: two modules importing each other are found.
    graph = {"a": {"b"}, "b": {"a"}}
    monkeypatch.setattr(sys.modules[__name__], "_graph", lambda: graph)
    with pytest.raises(pytest.fail.Exception, match="import cycle: a → b → a"):
        test_no_import_cycle_anywhere_in_the_package()


def test_functions_are_short_or_say_why():
    long = []
    for path in PACKAGE.rglob("*.py"):
        lines = path.read_text().splitlines()
        for node in ast.walk(ast.parse("\n".join(lines))):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                n = node.end_lineno - node.lineno + 1
                if n > MAX_FUNCTION_LINES and "# long:" not in lines[node.lineno - 1]:
                    long.append(f"{path.relative_to(PACKAGE)}:{node.lineno} {node.name} ({n} lines)")
    assert not long, "\n".join(long)


def test_cli_only_assembles():
    assert len((PACKAGE / "cli.py").read_text().splitlines()) < 120
