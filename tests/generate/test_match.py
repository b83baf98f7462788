"""`topobench generate RECIPE --match SPLIT`: a split calibrated to a reference — here the tiny split
itself, whose ratio quantiles are known and whose first world a regeneration builds again, so every
band can be filled but one made impossible on purpose — and the refusals."""

import json
import re
import shutil
from dataclasses import replace

import numpy as np
import pytest

from tests.conftest import EXAMPLE_SPLIT, topobench, topobench_process, write_tiny_recipe
from topobench_sim.ambiguity.calibration import Stratum, defining_value
from topobench_sim.check import check_split
from topobench_sim.io.split import read_split, write_split_files
from topobench_sim.records import CASE_TYPES, Split


@pytest.mark.slow
def test_match_fills_every_quantile_band_of_a_reference_and_reports_the_one_it_cannot(tiny_split, tmp_path):
    # The reference: the cases the tiny split kept from its first world (round 0, which a regeneration
    # builds again, window for window), plus one A+P case at r = 40 that no tiny world can match.
    tiny = read_split(tiny_split)
    first = tuple(c for c in tiny.cases if not re.search(r"-v\d+$", c.env))
    assert {c.type for c in first} >= {"A+P"}, [(c.env, c.type) for c in tiny.cases]
    impossible = replace(next(c for c in first if c.type == "A+P"), id="impossible", ratio=40.0)
    shutil.copytree(tiny_split, tmp_path / "reference")
    write_split_files(Split(tiny.params, first + (impossible,), tiny.recipe), tmp_path / "reference")
    reference = read_split(tmp_path / "reference")
    counts = {t: sum(c.type == t for c in reference.cases) for t in CASE_TYPES}
    # The recipe: the tiny one, asking for as many cases as the reference holds (so every band asks for
    # what the reference has in it), all test cases, one round.
    recipe = write_tiny_recipe(tmp_path / "recipe")
    text = re.sub(r"cases: \{.*\}", "cases: {" + ", ".join(f"{t}: {n}" for t, n in counts.items()) + "}",
                  recipe.read_text()).replace("max_rounds: 4", "max_rounds: 1")
    recipe.write_text(text + "val_share: 0.0\n")
    r = topobench_process("generate", recipe, "--match", tmp_path / "reference", "--out", tmp_path / "matched", "--quiet")
    assert r.returncode == 0, r.stderr
    match = json.loads((tmp_path / "matched" / "generation" / "report.json").read_text())["match"]
    for t in CASE_TYPES:
        values = [defining_value(c) for c in reference.cases if c.type == t]
        bands = [b for b in match["strata"] if b["type"] == t]
        if not values:
            assert not bands
            continue
        edges = np.unique(np.quantile(values, np.linspace(0, 1, 6)))   # five quantile bands, equal ones merged
        assert [b["low"] for b in bands] + [bands[-1]["high"]] == pytest.approx(edges.tolist() * (2 if len(edges) == 1 else 1))
        inside = [sum(bool(Stratum(t, b["low"], b["high"], 0, b["closed"]).holds(v)) for v in values) for b in bands]
        assert [b["requested"] for b in bands] == inside   # the reference's own counts per band
    top = next(b for b in match["strata"] if b["type"] == "A+P" and b["high"] == 40.0)
    assert top["requested"] == 1 and top["achieved"] == 0
    # Every other band is filled exactly; the one that cannot be is named, and never widened.
    assert all(b["achieved"] == b["requested"] for b in match["strata"] if b is not top), match["strata"]
    assert match["unfilled"] == [f"A+P band [{top['low']:.3f}, 40.000]: 0 of 1 cases (no more candidate window measured in it)"]
    assert f"unfilled: {match['unfilled'][0]}" in r.stdout
    split = read_split(tmp_path / "matched")
    assert all(c.ratio is None or c.ratio < top["low"] for c in split.cases)
    assert split.recipe["matched_to"]["split"] == tiny.params.name and len(split.recipe["strata"]) == len(match["strata"])
    # How recognisable the revisits are, reference and matched split side by side (S⁺ quartiles, recomputed).
    for key, cases in (("s_plus", reference.cases), ("s_plus_achieved", split.cases)):
        for t in ("A+P", "P.O."):
            v = [c.s_plus for c in cases if c.type == t]
            assert (t in match[key]) == bool(v)
            if v:
                assert match[key][t] == pytest.approx(np.percentile(v, [0, 25, 50, 75, 100]).tolist(), abs=1e-9)
    report = (tmp_path / "matched" / "generation" / "report.md").read_text()
    assert "## Calibrated to tiny" in report and match["unfilled"][0] in report
    assert "How recognisable the revisits' true places are" in report
    assert (tmp_path / "matched" / "generation" / "match.png").is_file()
    assert check_split(tmp_path / "matched") == []


def test_match_refuses_a_reference_typed_with_another_model(tmp_path):
    r = topobench("generate", write_tiny_recipe(tmp_path / "recipe"), "--match", EXAMPLE_SPLIT, "--out", tmp_path / "s")
    assert r.returncode == 2 and len(r.stderr.splitlines()) == 1, r.stderr
    assert "typed with example-synthetic" in r.stderr and not (tmp_path / "s").exists()
