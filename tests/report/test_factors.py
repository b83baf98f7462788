"""Difficulty factors in the statistics and the report (report/factors.py): the table of accuracy
against each factor worked out by hand on the example split, the figures drawn, `topobench stats`
carrying them (the report's page: tests/viz/test_report.py); on the tiny generated split, factors
measured from rendered tours."""

import json

import numpy as np
import pytest

from topobench_sim.io.split import read_split
from topobench_sim.report.factors import accuracy_vs_factors, factor_accuracy_markdown, factor_table
from topobench_sim.scoring.rates import Rate

from tests.conftest import EXAMPLE_SPLIT, as_schema_2
from tests.conftest import topobench as run  # in-process: the CLI without process start-up


def _hand(split):
    """Answers of a 'hand' mapper: the true place for revisits whose aliased extent is below 5, −1
    ('new place', a success) for A.O. cases of the loop variant and map index 0 for the others."""
    out = {}
    for c in split.cases:
        if c.is_revisit:
            out[c.id] = c.gt[-1][0] if c.factors.aliased_extent < 5 else -1
        else:
            out[c.id] = -1 if c.variant == "loop" else 0
    return out


def test_the_table_of_accuracy_against_factors_by_hand():
    split = read_split(EXAMPLE_SPLIT)
    splits = {"example": (split.cases, split.params.d, split.params.measure)}
    table = factor_accuracy_markdown(splits, {"hand": _hand(split)})

    def row(factor, group, label, k, n):
        r = Rate(k, n)
        return f"| example | hand | {factor} | {group} | {label} | {k}/{n} | {r.rate:.3f} [{r.ci[0]:.3f}, {r.ci[1]:.3f}] |"

    # Test cases (tests/scoring/test_bins.py): P.O. extent 0 ×8, A+P 4 ×2, 7 ×2, 9 ×2; A.O. 6 ×2, 9 ×4.
    for line in (row("aliased_extent", "revisits", "[0, 1)", 8, 8), row("aliased_extent", "revisits", "[3, 5)", 2, 2),
                 row("aliased_extent", "revisits", "[5, 9]", 0, 4), row("aliased_extent", "A.O.", "[5, 9]", 3, 6),
                 row("lateral_m", "revisits", "[0, 0.1)", 10, 14), row("condition_pair", "A.O.", "day → dusk", 3, 6)):
        assert line in table.splitlines(), line
    assert row("aliased_extent", "revisits", "[5, 9]", 0, 4).endswith("| 0.000 [0.000, 0.445] |")
    assert "lateral_m | A.O." not in table  # novel cases have no viewpoint gap
    # A mapper whose answers miss the split's cases, or none at all: nothing to bin, said in one line.
    assert factor_accuracy_markdown(splits, {}).startswith("No mapper has a BLA_max threshold")


def test_the_figure_and_the_stats_table(tmp_path):
    split = read_split(EXAMPLE_SPLIT)
    old = read_split(as_schema_2(EXAMPLE_SPLIT, tmp_path / "old"))
    p = accuracy_vs_factors({"example": (split.cases, split.params.d, split.params.measure)}, {"hand": _hand(split)},
                            tmp_path / "acc.png")
    assert p[0].read_bytes()[:4] == b"\x89PNG"
    table = factor_table([("example", split.cases), ("old", old.cases)]).splitlines()
    # Every case, validation too: A+P extents 4, 4, 7, 7, 9, 9 and the validation revisit-47's 7, 7.
    assert "| example | A+P | 8 | 7 (6.25–7.5) | 0 (0–0) | 0 (0–0) | 1 (1–1) | day → dusk 8 |" in table
    assert "| example | A.O. | 8 | 8 (6.75–9) | — | — | 1 (1–1) | day → dusk 8 |" in table
    assert "| old | — | 26 | no factors (schema 2) |  |  |  |  |" in table


def test_stats_draw_and_tabulate_the_factors(tmp_path):
    r = run("stats", EXAMPLE_SPLIT, "--out", tmp_path / "stats")
    assert r.returncode == 0, r.stderr
    assert "## Difficulty factors" in r.stdout and (tmp_path / "stats" / "factors.png").read_bytes()[:4] == b"\x89PNG"
    assert "![difficulty factors](factors.png)" in (tmp_path / "stats" / "stats.md").read_text()


@pytest.mark.slow
def test_factors_of_the_tiny_split_come_from_its_rendered_tours(tiny_split, tmp_path):
    split = read_split(tiny_split)
    meta = {p.name: json.loads((p / "meta.json").read_text())["condition"] for p in (tiny_split / "traversals").iterdir()}
    m = split.params.measure
    for c in split.cases:
        f = c.factors
        assert f.condition_pair == (meta[c.map.traversal], meta[c.test.traversal])
        assert (f.aliased_extent == 0) == (c.type == "P.O.") and 0 <= f.aliased_extent <= m.L - m.la + 1
        if c.is_revisit:  # the nearest ground-truth member lies within the ground truth's radius and heading
            assert 0 <= f.viewpoint_gap.lateral_m <= m.gt_radius and 0 <= f.viewpoint_gap.yaw_deg <= m.gt_heading_deg
        else:
            assert f.viewpoint_gap is None
        assert 0.5 < f.spacing_ratio < 2.0  # both tours keyframed at the recipe's spacing
    r = run("stats", tiny_split, "--out", tmp_path / "stats")
    assert r.returncode == 0 and (tmp_path / "stats" / "factors.png").is_file()
    assert any(line.startswith(f"| {split.params.name} | A+P |") for line in r.stdout.splitlines())
