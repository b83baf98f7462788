"""Every shipped generator recipe in miniature, without rendering: the worlds of its first round are
built and toured as generation tours them, and each has an unmapped wing where whole test windows
run more than the halo from every mapped keyframe (the A.O. material). `make demo` generates the
demo recipe in full."""

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from topobench_sim.generate.pipeline import Aim, _round_plans, _round_roles, _sessions
from topobench_sim.generate.recipe import load_generator
from topobench_sim.generate.real import is_real_recipe
from topobench_sim.generate.units import environment, unit_route, variant_recipe
from topobench_sim.world import build_world, load_recipe

ROOT = Path(__file__).resolve().parents[2]
SYNTHETIC = [p for p in sorted((ROOT / "generators").glob("*.yaml")) if not is_real_recipe(p)]


def _longest_run(mask: np.ndarray, s: np.ndarray) -> float:
    """The longest travelled distance (m) over consecutive keyframes where `mask` holds."""
    best, start = 0.0, None
    for i, m in enumerate(mask):
        start = (i if start is None else start) if m else None
        if start is not None:
            best = max(best, float(s[i] - s[start]))
    return best


@pytest.mark.parametrize("path", SYNTHETIC, ids=lambda p: p.stem)
def test_every_world_of_a_shipped_recipe_has_room_for_novel_windows(path, tmp_path):
    recipe = load_generator(path)
    # Buildings of several storeys, whose wing is a whole floor, are toured storey by storey:
    # tests/generate/test_storeys.py generates one and finds its A.O. windows upstairs.
    scenes = [(str(p), s) for p in recipe.scenes if (s := load_recipe(p)).storeys == 1]
    # The first two worlds of each scene (the full benchmark has seven; a round numbers its worlds the
    # same however many it has): each scene's wing and tours are its own, its world seeds only move
    # furniture (tests/world/test_geodesic.py builds other seeds).
    n = min(2, recipe.worlds)
    plans, units, _ = _round_plans(recipe, scenes, 0, "as-is", tmp_path, n)
    assert len(units) == 2 * len(plans) == 2 * n * len(scenes)
    for plan, map_unit, test_unit in zip(plans, units[::2], units[1::2]):
        world = build_world(variant_recipe(load_recipe(Path(map_unit.scene)), map_unit.world_seed, map_unit.fidelity_mode))
        wing = set(world.unmapped_regions())
        assert wing and not wing & set(map_unit.waypoints), plan.env
        m, t = unit_route(world, map_unit), unit_route(world, test_unit)  # as generation tours them
        assert not {r for r in m.regions if r} & wing, f"{plan.env}: the mapping tour entered its unmapped wing"
        far = np.min(np.linalg.norm(t.xy[:, None] - m.xy[None], axis=2), axis=1) > recipe.measure.halo
        # Room for two novel windows at the map's spacing (a driven tour's keyframes are spaced otherwise).
        run = _longest_run(far, t.s)
        assert run >= 2 * recipe.measure.L * recipe.spacing, (plan.env, run)


@pytest.mark.parametrize("path", SYNTHETIC[:1], ids=lambda p: p.stem)
def test_once_every_ao_quota_is_filled_the_test_tours_revisit_the_whole_map_and_skip_the_wing(path, tmp_path):
    # A round that wants no more A.O. cases has no use for the unmapped wing: its test tours drive every
    # mapped region instead (the revisit material), so each world gives more revisit windows per frame.
    recipe = load_generator(path)
    scenes = [(str(p), s) for p in recipe.scenes if (s := load_recipe(p)).storeys == 1][:2]
    plans, units, _ = _round_plans(recipe, scenes, 1, "lower", tmp_path, 1, revisits_only=True)
    for plan, map_unit, test_unit in zip(plans, units[::2], units[1::2]):
        world = build_world(variant_recipe(load_recipe(Path(map_unit.scene)), map_unit.world_seed, map_unit.fidelity_mode))
        wing = set(world.unmapped_regions())
        assert set(test_unit.waypoints) == set(map_unit.waypoints) and not wing & set(test_unit.waypoints), plan.env
        t = unit_route(world, test_unit)
        assert not {r for r in t.regions if r} & wing, f"{plan.env}: the test tour entered the wing"
        assert plan.revisited == 1.0
    plans, _, _ = _round_plans(recipe, scenes, 1, "lower", tmp_path, 1)
    assert all(0 < p.revisited < 1 for p in plans)  # a sample of the mapped regions, and the wing


def test_a_round_of_test_sessions_drives_a_new_test_tour_through_round_0s_worlds_and_renders_no_map(tmp_path):
    # Once every A.O. quota is filled, a later round builds no world: another robot comes back to the
    # mapped buildings of round 0 under another condition. Its mapping units are round 0's own (on disk,
    # not rendered again); its test tours are new ones, named apart, through every mapped region; each
    # world keeps the role round 0 gave it, and the aim picks the first worlds of each role.
    recipe = replace(load_generator(ROOT / "generators" / "topobench-sim.yaml"), worlds=5)  # roles per world
    scenes = [(str(p), load_recipe(p)) for p in recipe.scenes[:1]]
    plans0, units0, lights0 = _round_plans(recipe, scenes, 0, "as-is", tmp_path)
    roles = _round_roles(recipe, plans0, 0, None)
    sessions = _sessions(recipe, scenes, roles, Aim(1, 2), 2)
    for _, scene in scenes:
        picked = [roles[environment(scene, 0, k, "as-is")[0]] for k in sessions[scene.name]]
        assert sorted(picked) == ["test", "test", "val"], scene.name
    plans, units, lights = _round_plans(recipe, scenes, 2, "as-is", tmp_path, None, True, sessions)
    first = {u.out: u for u in units0[::2]}
    old_tests = {u.out for u in units0[1::2]}
    for plan, map_unit, test_unit in zip(plans, units[::2], units[1::2]):
        assert first[map_unit.out] == map_unit, plan.env  # round 0's mapping unit, bytes and all
        assert test_unit.out not in old_tests and test_unit.fidelity_mode == "as-is"
        assert set(test_unit.waypoints) == set(map_unit.waypoints) and plan.revisited == 1.0
    before = dict(zip([p.env for p in plans0], lights0))
    assert all(before[p.env] != light for p, light in zip(plans, lights))  # another condition than round 0's
    # A later session takes a condition the world has not been toured in while one is left (round 3 of
    # three conditions would be round 0's again), then the round's own: the same condition another day.
    had = {p.env: [q.condition, p.condition] for p, q in zip(plans, [plans0[[x.env for x in plans0].index(p.env)] for p in plans])}
    third, _, _ = _round_plans(recipe, scenes, 3, "as-is", tmp_path, None, True, sessions, had)
    assert all(t.condition not in had[t.env] for t in third)
    full = {e: [0, 1, 2] for e in had}
    again, _, _ = _round_plans(recipe, scenes, 3, "as-is", tmp_path, None, True, sessions, full)
    ks = sessions[scenes[0][1].name]  # the plans follow the session worlds' order
    assert [p.condition for p in again] == [(3 + k) % 3 for k in ks]
    with pytest.raises(ValueError, match="as they are"):
        _round_plans(recipe, scenes, 1, "lower", tmp_path, None, True, sessions)


def test_a_round_of_sessions_aimed_at_fewer_scenes_drives_through_a_seeded_draw_of_them():
    # The last few cases of a session round: the aim asks for two scenes, and the round's shuffle (seed,
    # round) picks which; the others get no session. Another round draws again; the same round, the same.
    recipe = replace(load_generator(ROOT / "generators" / "topobench-sim.yaml"), worlds=5)
    scenes = [(str(p), load_recipe(p)) for p in recipe.scenes]
    roles = {environment(scene, 0, k, "as-is")[0]: "val" if k == 2 else "test" for _, scene in scenes for k in range(5)}
    every = _sessions(recipe, scenes, roles, Aim(1, 0), 2)
    assert all(ks == [2] for ks in every.values())  # each scene's validation world
    picked = {r: {name for name, ks in _sessions(recipe, scenes, roles, Aim(1, 0, scenes=2), r).items() if ks}
              for r in range(2, 8)}
    assert all(len(names) == 2 for names in picked.values())
    assert len({frozenset(names) for names in picked.values()}) > 1  # not always the same two
    assert picked[2] == {name for name, ks in _sessions(recipe, scenes, roles, Aim(1, 0, scenes=2), 2).items() if ks}
    assert all(every[name] == ks for name, ks in _sessions(recipe, scenes, roles, Aim(1, 0, scenes=2), 2).items() if ks)
    other = replace(recipe, seed=recipe.seed + 1)  # the draw follows the recipe's seed too
    assert any({n for n, ks in _sessions(other, scenes, roles, Aim(1, 0, scenes=2), r).items() if ks} != picked[r]
               for r in range(2, 8))


def test_sessions_serve_the_p_o_cases_and_new_worlds_with_exact_twins_the_a_p_cases(tmp_path):
    # With every A.O. quota filled, a round for P.O. (what half-faithful twins were for) drives test
    # sessions through round 0's worlds; a round for A+P builds new worlds with exact twins, as before.
    from topobench_sim.generate.pipeline import Pool, _next_round, quotas

    recipe = load_generator(ROOT / "generators" / "tiny.yaml")
    scenes = [(str(p), load_recipe(p)) for p in recipe.scenes]
    want = quotas(recipe)
    po = _next_round(recipe, scenes, Pool(), want, 1, {"A+P": 0, "P.O.": 3, "A.O.": 0}, False, tmp_path)
    assert po.sessions and po.mode == "as-is" and po.plans[0].test_name.endswith("-s1")
    ap = _next_round(recipe, scenes, Pool(), want, 1, {"A+P": 2, "P.O.": 0, "A.O.": 0}, False, tmp_path)
    assert not ap.sessions and ap.mode == "raise" and ap.units[0].fidelity_mode == "raise"
    assert ap.plans[0].revisited == 1.0  # no wing: A.O. is filled
