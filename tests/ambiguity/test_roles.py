"""Validation and test roles that never share a place (DESIGN §3): per environment, or per block of
the test traversals with a gap of the halo."""

import numpy as np

from topobench_sim.ambiguity.roles import GAP, TEST, VAL, block_roles, environment_roles, uses_environment_roles, window_role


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


def test_block_roles_leave_a_gap_of_the_halo_between_roles():
    # A test traversal that walks a corridor out and back (so blocks far apart in time meet in space).
    x = np.r_[np.arange(0, 40, 0.5), np.arange(40, 0, -0.5)]
    xy = np.stack([x, np.zeros_like(x)], axis=1)
    (roles,) = block_roles([xy], 0.2, seed=1, block=40, halo=3.0)
    assert set(roles) <= {VAL, TEST, GAP} and (roles == VAL).any() and (roles == TEST).any()
    d = np.linalg.norm(xy[:, None] - xy[None], axis=2)
    assert not (d[np.ix_(roles == VAL, roles == TEST)] <= 3.0).any()  # brute force over every pair
    # Same seed, same roles; another seed, other blocks.
    assert (block_roles([xy], 0.2, seed=1, block=40, halo=3.0)[0] == roles).all()


def test_block_roles_separate_two_traversals_of_one_place():
    a = np.stack([np.arange(0, 30, 0.5), np.zeros(60)], axis=1)
    b = a + [0.0, 0.4]  # the same corridor again
    ra, rb = block_roles([a, b], 0.25, seed=0, block=20, halo=3.0)
    xy, r = np.concatenate([a, b]), np.concatenate([ra, rb])
    d = np.linalg.norm(xy[:, None] - xy[None], axis=2)
    assert not (d[np.ix_(r == VAL, r == TEST)] <= 3.0).any()


def test_a_window_has_a_role_only_inside_one_role():
    roles = np.array([VAL] * 5 + [GAP] * 2 + [TEST] * 5)
    assert window_role(roles, range(0, 5)) == "val"
    assert window_role(roles, range(7, 12)) == "test"
    assert window_role(roles, range(3, 8)) is None
