"""`topobench generate RECIPE --match SPLIT`: a split calibrated to a reference — here the tiny split
itself, whose ratio quantiles are known, so every band can be filled — and the refusals."""

import json

import numpy as np
import pytest

from tests.conftest import EXAMPLE_SPLIT, topobench, topobench_process, write_tiny_recipe
from topobench_sim.ambiguity.calibration import defining_value
from topobench_sim.check import check_split
from topobench_sim.io.split import read_split
from topobench_sim.records import CASE_TYPES


@pytest.mark.slow
def test_match_fills_every_quantile_band_of_a_reference(tiny_split, tmp_path):
    reference = read_split(tiny_split)
    r = topobench_process("generate", write_tiny_recipe(tmp_path / "recipe"), "--match", tiny_split,
                          "--out", tmp_path / "matched", "--quiet")
    assert r.returncode == 0, r.stderr
    match = json.loads((tmp_path / "matched" / "generation" / "report.json").read_text())["match"]
    for t in CASE_TYPES:
        values = [defining_value(c) for c in reference.cases if c.type == t]
        bands = [b for b in match["strata"] if b["type"] == t]
        edges = np.unique(np.quantile(values, np.linspace(0, 1, 6)))   # five quantile bands, equal ones merged
        assert [b["low"] for b in bands] + [bands[-1]["high"]] == pytest.approx(edges.tolist())
        # The reference's own proportions at the recipe's own total: the same counts per type.
        assert sum(b["requested"] for b in bands) == len(values)
    assert all(b["achieved"] == b["requested"] for b in match["strata"]), match["strata"]
    assert match["unfilled"] == [] and f"{len(match['strata'])} of {len(match['strata'])} bands filled" in r.stdout
    split = read_split(tmp_path / "matched")
    assert split.recipe["matched_to"]["split"] == reference.params.name and len(split.recipe["strata"]) == len(match["strata"])
    report = (tmp_path / "matched" / "generation" / "report.md").read_text()
    assert "## Calibrated to tiny" in report and "Every band is filled." in report
    assert (tmp_path / "matched" / "generation" / "match.png").is_file()
    assert check_split(tmp_path / "matched") == []


def test_match_refuses_a_reference_typed_with_another_model(tmp_path):
    r = topobench("generate", write_tiny_recipe(tmp_path / "recipe"), "--match", EXAMPLE_SPLIT, "--out", tmp_path / "s")
    assert r.returncode == 2 and len(r.stderr.splitlines()) == 1, r.stderr
    assert "typed with example-synthetic" in r.stderr and not (tmp_path / "s").exists()
