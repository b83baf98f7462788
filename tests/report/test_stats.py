"""The generation report (report/stats.py): how a round's worlds read, and a matched split's S⁺ beside its
reference's."""

from topobench_sim.report.stats import _recognition_markdown, _round_worlds


def test_a_round_says_whose_worlds_it_toured_and_in_how_many_scenes():
    assert _round_worlds({"worlds": 25}) == "25"  # a round that built its worlds
    assert _round_worlds({"worlds": 25, "worlds_of": 0}) == "25 (round 0's, again)"
    assert _round_worlds({"worlds": 1, "worlds_of": 0, "scenes": 1}) == "1 (round 0's, again; in 1 scene)"
    assert _round_worlds({"worlds": 4, "worlds_of": 0, "scenes": 3}) == "4 (round 0's, again; in 3 scenes)"


def test_a_matched_split_sets_its_revisits_s_plus_beside_the_references():
    match = {"s_plus": {"A+P": [0.32, 0.33, 0.34, 0.35, 0.38], "P.O.": [0.3, 0.33, 0.35, 0.37, 0.46]},
             "s_plus_achieved": {"P.O.": [0.42, 0.53, 0.56, 0.59, 0.73]}}
    table = _recognition_markdown(match)
    assert "| A+P | 0.32 / 0.33 / 0.34 / 0.35 / 0.38 | — |" in table          # none kept of this type
    assert "| P.O. | 0.30 / 0.33 / 0.35 / 0.37 / 0.46 | 0.42 / 0.53 / 0.56 / 0.59 / 0.73 |" in table
    assert table.index("| A+P |") < table.index("| P.O. |")
    assert _recognition_markdown({"s_plus_achieved": match["s_plus_achieved"]}) == ""  # matched before the profile
