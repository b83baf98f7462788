"""Validation and test roles that never share a place (DESIGN §3): per environment, or per block of
the test traversals with a gap of the halo."""

import numpy as np

from topobench_sim.ambiguity.roles import (GAP, TEST, VAL, RoleWindow, block_roles, environment_roles,
                                           uses_environment_roles, window_role)


def test_environment_roles_take_a_share_of_each_scene_by_seed():
    groups = {"office": [f"office-w{k}" for k in range(7)], "home": [f"home-w{k}" for k in range(7)]}
    roles = environment_roles(groups, 0.2, seed=3)
    assert sum(r == "val" for n, r in roles.items() if n.startswith("office")) == 1
    assert sum(r == "val" for n, r in roles.items() if n.startswith("home")) == 1
    assert environment_roles(groups, 0.2, seed=3) == roles
    assert environment_roles({"one": ["a"]}, 0.2, seed=0) == {"a": "test"}


def test_environment_roles_need_enough_worlds():
    assert uses_environment_roles(7, 0.2) and uses_environment_roles(5, 0.2)
    assert not uses_environment_roles(1, 0.2) and not uses_environment_roles(4, 0.2)


def _windows(track: int, ends, kind: str, length: int = 10) -> list[RoleWindow]:
    return [RoleWindow(track, tuple(range(e - length + 1, e + 1)), kind) for e in ends]


def _no_val_test_pair_within(xy, roles, halo=3.0) -> bool:
    d = np.linalg.norm(xy[:, None] - xy[None], axis=2)  # brute force over every pair
    return not (d[np.ix_(roles == VAL, roles == TEST)] <= halo).any()


def test_block_roles_leave_a_gap_of_the_halo_between_roles():
    # A test traversal that walks a corridor out and back (so blocks far apart in time meet in space).
    x = np.r_[np.arange(0, 40, 0.5), np.arange(40, 0, -0.5)]
    xy = np.stack([x, np.zeros_like(x)], axis=1)
    windows = _windows(0, range(9, 160, 2), "P.O.")
    (roles,) = block_roles([xy], windows, 0.2, seed=1, block=20, halo=3.0).roles
    assert set(roles) <= {VAL, TEST, GAP} and (roles == VAL).any() and (roles == TEST).any()
    assert _no_val_test_pair_within(xy, roles)
    # Same seed, same roles.
    assert (block_roles([xy], windows, 0.2, seed=1, block=20, halo=3.0).roles[0] == roles).all()


def test_block_roles_separate_two_traversals_of_one_place():
    a = np.stack([np.arange(0, 30, 0.5), np.zeros(60)], axis=1)
    b = a + [0.0, 0.4]  # the same corridor again
    windows = _windows(0, range(9, 60, 2), "A+P") + _windows(1, range(9, 60, 2), "A+P")
    ra, rb = block_roles([a, b], windows, 0.25, seed=0, block=20, halo=3.0).roles
    assert (np.r_[ra, rb] == VAL).any()
    assert _no_val_test_pair_within(np.concatenate([a, b]), np.r_[ra, rb])


def test_validation_blocks_are_drawn_among_the_stretches_that_hold_cases():
    # 200 keyframes 1 m apart; cases only in the second half (an A+P stretch at keyframes 100–160,
    # a P.O. one at 165–199): a block drawn without regard to cases would often hold none.
    xy = np.stack([np.arange(200.0), np.zeros(200)], axis=1)
    windows = _windows(0, range(109, 161, 2), "A+P") + _windows(0, range(174, 200), "P.O.")
    for seed in range(6):
        drawn = block_roles([xy], windows, 0.2, seed=seed, block=20, halo=3.0)
        (roles,) = drawn.roles
        got = {(w.type, window_role(roles, w.keys)) for w in windows}
        assert {("A+P", "val"), ("A+P", "test"), ("P.O.", "val"), ("P.O.", "test")} <= got, (seed, got)
        assert drawn.notes == ()
        assert _no_val_test_pair_within(xy, roles)
        # Only blocks that hold case windows are validation blocks.
        assert not (roles[:100] == VAL).any()


def test_a_type_that_cannot_be_validated_is_said_why():
    # Six A.O. windows, all inside one block of 20: validating any would take every A.O. test case.
    xy = np.stack([np.arange(100.0), np.zeros(100)], axis=1)
    windows = _windows(0, range(49, 60, 2), "A.O.") + _windows(0, range(79, 100, 2), "P.O.")  # A.O.: keyframes 40–59
    drawn = block_roles([xy], windows, 0.2, seed=0, block=20, halo=3.0)
    (roles,) = drawn.roles
    assert "val" not in {window_role(roles, w.keys) for w in windows if w.type == "A.O."}
    assert "val" in {window_role(roles, w.keys) for w in windows if w.type == "P.O."}
    assert len(drawn.notes) == 1 and drawn.notes[0].startswith("A.O.: no validation case among its 6")
    # A type with fewer than five cases needs none, and gets no note.
    few = block_roles([xy], windows[:4], 0.2, seed=0, block=20, halo=3.0)
    assert few.notes == ()
    # No share, no validation.
    none = block_roles([xy], windows, 0.0, seed=0, block=20, halo=3.0)
    assert not (none.roles[0] == VAL).any() and none.notes == ()


def test_a_window_has_a_role_only_inside_one_role():
    roles = np.array([VAL] * 5 + [GAP] * 2 + [TEST] * 5)
    assert window_role(roles, range(0, 5)) == "val"
    assert window_role(roles, range(7, 12)) == "test"
    assert window_role(roles, range(3, 8)) is None
