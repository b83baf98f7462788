"""A generation round after the first is composed from the yields the earlier rounds measured
(generate/pipeline.py, `aimed_round`): hand-worked cases."""

from topobench_sim.ambiguity.roles import environment_roles
from topobench_sim.generate.pipeline import Aim, aimed_round


def _round(twins, val_worlds, test_worlds, val=None, test=None, revisited=None):
    r = {"twins": twins, "worlds_by_role": {"val": val_worlds, "test": test_worlds},
         "kept_by_role": {"val": val or {}, "test": test or {}}}
    return r if revisited is None else {**r, "revisited": revisited}


def test_only_validation_worlds_when_only_validation_cases_are_missing():
    # Like the third round an earlier full benchmark needed: a "lower" round kept 28 validation P.O.
    # cases on 4 validation worlds (7 each); 23 are missing, every test quota is full. 1.5 · 23 / (7 · 4
    # scenes) = 1.23: two validation worlds per scene, no test world. Predicted: min(23, 7 · 8) = 23.
    rounds = [_round("lower", 4, 24, val={"P.O.": 28}, test={"P.O.": 170, "A+P": 41})]
    short = {("P.O.", "val"): 23, ("P.O.", "test"): 0, ("A+P", "val"): 0, ("A+P", "test"): 0}
    assert aimed_round(rounds, short, "lower", scenes=4, most=7) == Aim(2, 0, {"P.O.": 23})


def test_a_yield_measured_under_the_other_twin_mode_predicts_the_type_the_new_mode_favours_without_margin():
    # The same yield measured on "as-is" twins: "lower" twins turn aliased revisits into P.O. ones (the
    # expected direction), so 23 / (7 · 4) = 0.82 → one validation world per scene, no margin. A+P, which "lower" twins make
    # fewer of, keeps its margin: 1.5 · 10 / (41 / 24 · 4) = 2.2 → 3 test worlds.
    rounds = [_round("as-is", 4, 24, val={"P.O.": 28}, test={"P.O.": 170, "A+P": 41})]
    short = {("P.O.", "val"): 23, ("P.O.", "test"): 0}
    assert aimed_round(rounds, short, "lower", scenes=4, most=7) == Aim(1, 0, {"P.O.": 23})
    assert aimed_round(rounds, {("A+P", "test"): 10}, "lower", scenes=4, most=7) == Aim(0, 3, {"A+P": 10})
    # With the types narrowed to bands (--match) a mode can push a measure out of them: the margin stays.
    assert aimed_round(rounds, short, "lower", scenes=4, most=7, banded=True) == Aim(2, 0, {"P.O.": 23})


def test_each_role_gets_what_its_own_yield_says_from_the_latest_round_of_the_same_twin_mode():
    # "lower" rounds kept 5 test P.O. per test world and 2 validation per validation world (the "as-is"
    # round's 7 and 10 do not count). 30 test wanted: 1.5 · 30 / (5 · 4) = 2.25 → 3 test worlds per scene;
    # 10 validation: 1.5 · 10 / (2 · 4) = 1.9 → 2. Predicted min(30, 60) + min(10, 16).
    rounds = [_round("as-is", 4, 24, val={"P.O.": 40}, test={"P.O.": 168}),
              _round("lower", 4, 24, val={"P.O.": 8}, test={"P.O.": 120})]
    short = {("P.O.", "val"): 10, ("P.O.", "test"): 30}
    assert aimed_round(rounds, short, "lower", scenes=4, most=7) == Aim(2, 3, {"P.O.": 40})


def test_a_round_whose_tours_revisit_more_of_the_map_is_predicted_to_keep_more_per_world():
    # A "lower" round's test tours revisited 0.6 of the mapped regions and kept 5 test P.O. per test
    # world; the next revisits all of them (every A.O. quota filled, no wing): 5 / 0.6 = 8.33 per world.
    # 50 wanted: 1.5 · 50 / (8.33 · 4) = 2.25 → 3 test worlds per scene (1.5 · 50 / (5 · 4) = 3.75 → 4
    # without the scaling), predicted min(50, int(8.33 · 12)) = 50.
    rounds = [_round("lower", 4, 24, test={"P.O.": 120}, revisited=0.6)]
    short = {("P.O.", "test"): 50}
    assert aimed_round(rounds, short, "lower", scenes=4, most=7, revisited=1.0) == Aim(0, 3, {"P.O.": 50})
    assert aimed_round(rounds, short, "lower", scenes=4, most=7) == Aim(0, 4, {"P.O.": 50})
    assert aimed_round(rounds, short, "lower", scenes=4, most=7, revisited=0.6) == Aim(0, 4, {"P.O.": 50})


def test_a_round_keeps_to_the_recipes_worlds_and_a_test_world_while_test_cases_are_missing():
    # 1 validation P.O. per validation world and 100 wanted: 38 validation worlds per scene asked, at
    # most 7 in all, one kept for the open test quota.
    rounds = [_round("as-is", 4, 24, val={"P.O.": 4}, test={"P.O.": 120})]
    short = {("P.O.", "val"): 100, ("P.O.", "test"): 1}
    aim = aimed_round(rounds, short, "lower", scenes=4, most=7)
    assert (aim.val, aim.test, aim.worlds) == (6, 1, 7)


def test_without_a_measured_yield_the_round_is_the_recipes_full_one():
    rounds = [_round("as-is", 4, 24, test={"P.O.": 120})]
    assert aimed_round(rounds, {("A.O.", "test"): 5}, "raise", scenes=4, most=7) is None
    assert aimed_round(rounds, {("P.O.", "val"): 5}, "lower", scenes=4, most=7) is None  # no val world kept one


def test_an_aimed_round_draws_its_validation_worlds_by_the_seeded_shuffle():
    groups = {"office-r2": [f"office-w{k}-v2" for k in range(3)]}
    roles = environment_roles(groups, 0.2, seed=5, n_val=2)
    assert sorted(roles.values()) == ["test", "val", "val"]
    assert environment_roles(groups, 0.2, seed=5, n_val=2) == roles
    assert list(environment_roles(groups, 0.2, seed=5, n_val=3).values()) == ["val"] * 3
    assert sorted(environment_roles(groups, 0.2, seed=5).values()) == ["test", "test", "val"]  # the share's rule


def test_a_round_of_test_sessions_is_capped_at_the_worlds_of_each_role_round_0_built():
    # Another test session per world of round 0, which has one validation and six test worlds per scene:
    # the test role's 1.5 · 167 / (8 · 4) = 7.8 → 8 worlds asked, 6 there; validation 1.5 · 40 / (9 · 4)
    # = 1.7 → 2 asked, 1 there, and neither takes from the other's. Predicted: min(167, 8 · 24) and
    # min(40, 9 · 4).
    rounds = [_round("as-is", 4, 24, val={"P.O.": 36}, test={"P.O.": 192}, revisited=1.0)]
    short = {("P.O.", "val"): 40, ("P.O.", "test"): 167}
    aim = aimed_round(rounds, short, "as-is", scenes=4, most=7, revisited=1.0, most_by_role={"val": 1, "test": 6})
    assert aim == Aim(1, 6, {"P.O.": 167 + 36})


def test_the_last_few_cases_of_a_session_round_take_sessions_in_only_as_many_scenes_as_they_need():
    # As in the full benchmark's third round: a session round through five scenes' worlds kept 57
    # validation P.O. cases on 5 validation worlds (11.4 each); 4 are missing. 1.5 · 4 / 11.4 = 0.53 → one
    # session in all, so one scene takes part, not five. Predicted: min(4, 11.4 · 1) = 4.
    rounds = [_round("as-is", 5, 20, val={"P.O.": 57}, test={"P.O.": 208}, revisited=1.0)]
    short = {("P.O.", "val"): 4, ("P.O.", "test"): 0}
    aim = aimed_round(rounds, short, "as-is", scenes=5, most=5, revisited=1.0, most_by_role={"val": 1, "test": 4})
    assert aim == Aim(1, 0, {"P.O.": 4}, scenes=1)
    # 30 missing need 1.5 · 30 / 11.4 = 3.9 → 4 sessions: four scenes of five, one validation world each.
    aim = aimed_round(rounds, {("P.O.", "val"): 30}, "as-is", scenes=5, most=5, revisited=1.0,
                      most_by_role={"val": 1, "test": 4})
    assert aim == Aim(1, 0, {"P.O.": 30}, scenes=4)
    # As many as there are scenes or more: every scene, as before.
    aim = aimed_round(rounds, {("P.O.", "val"): 50}, "as-is", scenes=5, most=5, revisited=1.0,
                      most_by_role={"val": 1, "test": 4})
    assert aim == Aim(1, 0, {"P.O.": 50})
    # Rounds that build new worlds are sized per scene, whatever the shortfall.
    assert aimed_round(rounds, short, "as-is", scenes=5, most=5).scenes is None
    # Both roles short: one spread for both. Validation 1.5 · 20 / 11.4 = 2.6 → 3 sessions, test 1.5 · 5 /
    # 10.4 = 0.7 → 1: three scenes, each with a validation and a test session (each role gets at least
    # what it needs).
    aim = aimed_round(rounds, {("P.O.", "val"): 20, ("P.O.", "test"): 5}, "as-is", scenes=5, most=5,
                      revisited=1.0, most_by_role={"val": 1, "test": 4})
    assert aim == Aim(1, 1, {"P.O.": 25}, scenes=3)
