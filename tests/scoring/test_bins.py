"""Factor bins (scoring/bins.py `factor_bins`) on the example split with hand-chosen successes: each
factor's bins per group, k and n counted by hand from the stored factors."""

from dataclasses import replace

import numpy as np

from topobench_sim.io.split import read_split
from topobench_sim.scoring.bins import NOVEL, REVISIT, FactorBin, factor_bins


def test_factor_bins_of_the_example_split_by_hand(example_split):
    # Test cases: P.O. extent 0 (8), A+P revisit-14 extent 4 (2), -17 7 (2), -19 9 (2); A.O. side-24 6 (2),
    # -27 9 (2), -29 9 (2). Successes: a revisit whose extent is below 5, an A.O. case in the loop variant.
    cases = [c for c in read_split(example_split).cases if c.role == "test"]
    ok = np.array([(c.factors.aliased_extent < 5) if c.is_revisit else c.variant == "loop" for c in cases])
    bins = factor_bins(cases, ok)
    assert [b for b in bins if b.factor == "aliased_extent"] == [
        FactorBin("aliased_extent", REVISIT, "[0, 1)", 8, 8), FactorBin("aliased_extent", REVISIT, "[3, 5)", 2, 2),
        FactorBin("aliased_extent", REVISIT, "[5, 9]", 0, 4), FactorBin("aliased_extent", NOVEL, "[5, 9]", 3, 6)]
    # The corridor's revisit repeats the map's poses: no lateral offset, no yaw, the same spacing; A.O. cases
    # have no viewpoint gap, so the gap bins revisits only.
    assert [b for b in bins if b.factor in ("lateral_m", "yaw_deg")] == [
        FactorBin("lateral_m", REVISIT, "[0, 0.1)", 10, 14), FactorBin("yaw_deg", REVISIT, "[0, 5)", 10, 14)]
    assert [b for b in bins if b.factor == "spacing_ratio"] == [
        FactorBin("spacing_ratio", REVISIT, "[0.95, 1.05)", 10, 14), FactorBin("spacing_ratio", NOVEL, "[0.95, 1.05)", 3, 6)]
    assert [b for b in bins if b.factor == "condition_pair"] == [
        FactorBin("condition_pair", REVISIT, "day → dusk", 10, 14), FactorBin("condition_pair", NOVEL, "day → dusk", 3, 6)]
    # Cases without factors (a schema-2 split) are in no factor bin.
    assert factor_bins([replace(c, factors=None) for c in cases], ok) == []
