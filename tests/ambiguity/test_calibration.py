"""Calibration to a reference split (`generate --match`): quantile bands of the reference's measured
ambiguity per type, counts in its proportions scaled to the recipe's total — hand-worked."""

from dataclasses import replace

import numpy as np
import pytest

from topobench_sim.ambiguity.calibration import (Stratum, band_fill, largest_remainder, match_strata, quantile_bands,
                                                 recognition_profile, stratum_of, unfilled_bands)
from topobench_sim.records import Case, SeqRef


def _case(ctype, value, i):
    ref = SeqRef("t", (0,))
    novel = ctype == "A.O."
    return Case(id=f"c{i}", env="e", type=ctype, variant="kidnapped", role="test", map=ref, intermediate=SeqRef("t", ()),
                test=ref, gt=((),) if novel else ((0,),), route_to_gt=() if novel else (0.0,), s_plus=None if novel else 1.0,
                s_minus=value, ratio=None if novel else value, distractor=0)


def test_largest_remainder_splits_a_total_in_proportion():
    # 9 : 13 of 6 → 2.45 : 3.55 → floors 2 : 3, the larger remainder (0.55) takes the last one.
    assert largest_remainder([9, 13], 6) == [2, 4]
    assert largest_remainder([1, 1, 1], 2) == [1, 1, 0]          # ties to the first
    assert largest_remainder([98, 1, 1], 3, at_least_one=True) == [1, 1, 1]
    assert largest_remainder([98, 1, 1], 3) == [3, 0, 0]
    assert largest_remainder([0, 5], 4, at_least_one=True) == [0, 4]
    assert sum(largest_remainder([3, 7, 11, 2], 17)) == 17


def test_quantile_bands_hold_the_reference_in_equal_shares():
    values = np.arange(10) / 10.0 + 0.05          # 0.05 … 0.95
    edges, counts = quantile_bands(values, 5)
    assert np.allclose(edges, np.quantile(values, [0, 0.2, 0.4, 0.6, 0.8, 1.0]))
    assert counts.tolist() == [2, 2, 2, 2, 2]
    # Equal quantiles merge: a reference of one value is one closed band holding it.
    edges, counts = quantile_bands([0.7, 0.7, 0.7], 5)
    assert edges.tolist() == [0.7, 0.7] and counts.tolist() == [3]
    s = Stratum("P.O.", 0.7, 0.7, 3, closed=True)
    assert s.holds(0.7) and not s.holds(0.71)


def test_match_strata_scale_the_reference_profile_to_the_recipe():
    # Reference: 10 P.O. at r = 0.05 … 0.5, 5 A+P at r = 1.0 … 1.4, no A.O.
    ref = [_case("P.O.", 0.05 * (i + 1), i) for i in range(10)] + [_case("A+P", 1.0 + 0.1 * i, 10 + i) for i in range(5)]
    strata = match_strata(ref, {"A+P": 2, "P.O.": 4, "A.O.": 3}, bands=2)
    # A.O. keeps its 3 (the reference has none); the other 6 go 10 : 5 → 4 P.O., 2 A+P.
    assert [(s.type, round(s.low, 3), round(s.high, 3), s.count, s.closed) for s in strata] == [
        ("A+P", 1.0, 1.2, 1, False), ("A+P", 1.2, 1.4, 1, True),
        ("P.O.", 0.05, 0.275, 2, False), ("P.O.", 0.275, 0.5, 2, True)]
    assert stratum_of(strata, "A+P", 1.2) == 1 and stratum_of(strata, "A+P", 1.5) is None
    assert stratum_of(strata, "A.O.", 0.5) is None
    kept = [_case("A+P", 1.1, 0), _case("A+P", 1.3, 1), _case("P.O.", 0.1, 2)]
    fill = band_fill(strata, kept)
    assert [(b["requested"], b["achieved"]) for b in fill] == [(1, 1), (1, 1), (2, 1), (2, 0)]
    lines = unfilled_bands(fill)
    assert lines == ["P.O. band [0.050, 0.275): 1 of 2 cases (no more candidate window measured in it)",
                     "P.O. band [0.275, 0.500]: 0 of 2 cases (no more candidate window measured in it)"]


def test_recognition_profile_gives_each_revisit_types_s_plus_quartiles():
    # Five P.O. cases with S⁺ 0.3, 0.4, 0.5, 0.6, 0.7: quartiles by linear interpolation 0.4, 0.5, 0.6.
    po = [replace(_case("P.O.", 0.5, i), s_plus=0.3 + 0.1 * i) for i in range(5)]
    ap = [replace(_case("A+P", 1.2, 9), s_plus=0.35)]
    ao = [_case("A.O.", 0.6, 10)]                  # novel: no true place, no S⁺
    profile = recognition_profile(po + ap + ao)
    assert list(profile) == ["A+P", "P.O."]      # CASE_TYPES order, A.O. absent
    assert profile["P.O."] == pytest.approx([0.3, 0.4, 0.5, 0.6, 0.7])
    assert profile["A+P"] == [0.35] * 5
    assert recognition_profile(ao) == {}
