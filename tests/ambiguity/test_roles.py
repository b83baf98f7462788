"""The validation role is a stratified, seeded share."""

from collections import Counter

from topobench_sim.ambiguity import assign_roles


def test_twenty_percent_of_each_type_and_environment():
    ids = [f"c{i:03d}" for i in range(100)]
    types = ["A+P"] * 10 + ["P.O."] * 60 + ["A.O."] * 30
    envs = ["office" if i % 2 else "home" for i in range(100)]
    roles = assign_roles(ids, types, envs, 0.2, seed=3)
    val = Counter((t, e) for t, e, r in zip(types, envs, roles) if r == "val")
    assert val == {("A+P", "home"): 1, ("A+P", "office"): 1, ("P.O.", "home"): 6, ("P.O.", "office"): 6,
                   ("A.O.", "home"): 3, ("A.O.", "office"): 3}


def test_same_seed_same_roles_and_order_does_not_matter():
    ids = [f"c{i}" for i in range(20)]
    types = ["P.O."] * 20
    envs = ["e"] * 20
    a = assign_roles(ids, types, envs, 0.2, seed=1)
    b = assign_roles(ids[::-1], types, envs, 0.2, seed=1)[::-1]
    assert a == b
    assert assign_roles(ids, types, envs, 0.2, seed=2) != a


def test_small_groups_still_get_one_validation_case():
    roles = assign_roles(["a", "b"], ["A+P", "A+P"], ["e", "e"], 0.2, seed=0)
    assert sorted(roles) == ["test", "val"]
    assert assign_roles(["a"], ["A+P"], ["e"], 0.2, seed=0) == ["test"]
