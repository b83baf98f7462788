"""The shipped demo recipe, generated as `make demo` does: 60+ cases, all types, both variants, in band."""

import subprocess
import sys
from pathlib import Path

import pytest

from topobench_sim.ambiguity.rederive import rederive
from topobench_sim.generate.recipe import load_generator
from topobench_sim.io.descriptors import read_descriptors
from topobench_sim.io.split import read_split

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.slow
def test_demo_recipe_generates_a_split_whose_types_rederive(tmp_path):
    out = tmp_path / "demo"
    r = subprocess.run([str(Path(sys.executable).parent / "topobench"), "generate", str(ROOT / "generators" / "demo.yaml"),
                        "--out", str(out), "--jobs", "2", "--quiet"], capture_output=True, text=True, timeout=1200)
    assert r.returncode == 0, r.stderr
    recipe = load_generator(ROOT / "generators" / "demo.yaml")
    split = read_split(out)
    assert len(split.cases) >= 60
    assert {c.type for c in split.cases} == {"A+P", "P.O.", "A.O."}
    assert {c.variant for c in split.cases} == {"loop", "kidnapped"}
    names = {c.test.traversal for c in split.cases} | {c.map.traversal for c in split.cases}
    desc = {n: read_descriptors(out, split.params.model, n)[0] for n in names}
    in_band = 0
    for c in split.cases:
        assert rederive(c, desc, split.params).type == c.type, c.id
        lo, hi = recipe.bands[c.type]
        value = c.s_minus if c.type == "A.O." else c.ratio
        in_band += lo <= value <= hi
    assert in_band >= 0.9 * len(split.cases)
