"""The generation report's rounds table (report/stats.py): how a round's worlds read."""

from topobench_sim.report.stats import _round_worlds


def test_a_round_says_whose_worlds_it_toured_and_in_how_many_scenes():
    assert _round_worlds({"worlds": 25}) == "25"  # a round that built its worlds
    assert _round_worlds({"worlds": 25, "worlds_of": 0}) == "25 (round 0's, again)"
    assert _round_worlds({"worlds": 1, "worlds_of": 0, "scenes": 1}) == "1 (round 0's, again; in 1 scene)"
    assert _round_worlds({"worlds": 4, "worlds_of": 0, "scenes": 3}) == "4 (round 0's, again; in 3 scenes)"
