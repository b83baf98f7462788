"""The shipped example split is exactly what its generator makes: same seed, same bytes."""

import filecmp
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).parent


def _tree(root: Path) -> list[str]:
    return sorted(str(p.relative_to(root)) for p in root.rglob("*") if p.is_file())


def test_regenerating_the_example_split_gives_identical_bytes(tmp_path):
    out = tmp_path / "example-split"
    subprocess.run([sys.executable, str(HERE / "make_example_split.py"), "--out", str(out)], check=True, timeout=120)
    shipped = HERE / "example-split"
    assert _tree(out) == _tree(shipped)
    for rel in _tree(shipped):
        assert filecmp.cmp(out / rel, shipped / rel, shallow=False), rel
