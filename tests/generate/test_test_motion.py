"""A generator recipe's `test_motion` block: the test tours (intermediate stretch and test, one
traversal) driven as a second robot would, the mapping tours as before; without the block every
tour is what it was; bad values are one line naming the file and the field."""

import hashlib
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from topobench_sim.errors import InputError
from topobench_sim.executor import Executor
from topobench_sim.generate.pipeline import _round_plans
from topobench_sim.generate.recipe import load_generator
from topobench_sim.generate.units import run_units, unit_route, variant_recipe
from topobench_sim.io.traversal import frames_csv_text, read_traversal
from topobench_sim.render.traversal import route_frames
from topobench_sim.routes import OdometryNoise, noisy_step
from topobench_sim.routes.motion import TestMotion
from topobench_sim.world import build_world, load_recipe

from tests.conftest import topobench as run  # in-process: the CLI without process start-up
from tests.conftest import write_tiny_recipe

# frames.csv of the tiny recipe's first round, rendered before test tours could be driven
# (commit b67f5de): the mapping tour and the test tour. A recipe without `test_motion` keeps them.
FRAMES_BEFORE = {"tiny-corridor-map": "5be0c32864627286fdaba295bca0698560ec37302b3b5a2e0986a37cb2c9da08",
                 "tiny-corridor-dusk": "50f0b525056167f0ff9907a660c579b814c0f6b4ec24b34285de1a2f640acb80"}


def _with_motion(folder: Path, block: str) -> Path:
    recipe = write_tiny_recipe(folder)
    recipe.write_text(recipe.read_text() + f"test_motion: {block}\n")
    return recipe


def _round(recipe, tmp_path):
    scenes = [(str(p), load_recipe(p)) for p in recipe.scenes]
    _, units, _ = _round_plans(recipe, scenes, 0, "as-is", tmp_path / "out")
    return units


def test_without_the_block_the_tours_are_the_ones_before(tmp_path):
    recipe = load_generator(write_tiny_recipe(tmp_path))
    assert recipe.test_motion is None and "test_motion" not in recipe.to_json()
    units = _round(recipe, tmp_path)
    assert all(u.motion is None for u in units)
    for u in units:
        world = build_world(variant_recipe(load_recipe(Path(u.scene)), u.world_seed, u.fidelity_mode))
        text = frames_csv_text(route_frames(unit_route(world, u), world.recipe.camera.height_m))
        assert hashlib.sha256(text.encode()).hexdigest() == FRAMES_BEFORE[Path(u.out).name], Path(u.out).name


def test_the_block_drives_the_test_tour_and_leaves_the_mapping_tour(tmp_path):
    plain = load_generator(write_tiny_recipe(tmp_path / "a"))
    recipe = load_generator(_with_motion(tmp_path / "b", "{lateral_sigma: 0.2, spacing: [0.4, 1.0]}"))
    assert recipe.test_motion == TestMotion(lateral_sigma=0.2, spacing=(0.4, 1.0))
    assert recipe.to_json()["test_motion"] == {**TestMotion().to_json(), "lateral_sigma": 0.2, "spacing": [0.4, 1.0]}
    assert {k: v for k, v in recipe.to_json().items() if k != "test_motion"} == plain.to_json()
    assert recipe.digest() != plain.digest()  # an interrupted generation is never resumed by the other recipe
    assert load_generator(_with_motion(tmp_path / "c", "{}")).test_motion == TestMotion()  # the defaults
    before, units = _round(plain, tmp_path), _round(recipe, tmp_path)
    same = [replace(u, scene=before[0].scene) for u in units]  # the copies of the scene lie in other folders
    assert same[0] == before[0]  # the mapping tour as it was
    assert same[1] == replace(before[1], motion=recipe.test_motion)  # the unit carries what defines the tour
    world = build_world(variant_recipe(load_recipe(Path(units[1].scene)), units[1].world_seed, "as-is"))
    test = unit_route(world, units[1])
    ds = np.diff(test.s)
    assert np.all(ds >= 0.4 - 1e-9) and np.all(ds <= 1.0 + 1e-9) and ds.std() > 0.02
    np.testing.assert_array_equal(test.t, np.arange(len(test.s)))
    # Odometry (routes/plan.py noisy_step, as a split derives it) runs on from the intermediate stretch
    # into the test: without noise, the steps of the one traversal integrate back to its poses.
    x, y, th = test.xy[0, 0], test.xy[0, 1], test.yaw[0]
    for i in range(1, len(test.s)):
        dx, dy, dth = noisy_step(test.xy[i - 1], test.yaw[i - 1], test.xy[i], test.yaw[i], OdometryNoise(0, 0, 0, 0),
                                 (0, i))
        x, y, th = x + np.cos(th) * dx - np.sin(th) * dy, y + np.sin(th) * dx + np.cos(th) * dy, th + dth
        assert np.hypot(x - test.xy[i, 0], y - test.xy[i, 1]) < 1e-9 and abs(np.angle(np.exp(1j * (th - test.yaw[i])))) < 1e-9


@pytest.mark.slow
def test_a_test_tour_renders_the_same_bytes_in_other_processes(tmp_path):
    recipe = load_generator(_with_motion(tmp_path, "{}"))
    test = _round(recipe, tmp_path)[1]
    short = replace(test, waypoints=test.waypoints[:2])  # room-1 → room-3: a dozen keyframes
    a, b = (tmp_path / k / "test" for k in "ab")
    run_units([replace(short, out=str(a)), replace(short, out=str(b))], Executor(jobs=2), progress=False)  # two workers
    ta = read_traversal(a)
    for rel in ["frames.csv", "meta.json"] + [f.image for f in ta.frames]:
        assert (a / rel).read_bytes() == (b / rel).read_bytes(), rel
    assert len(ta.frames) >= 6
    other = replace(short, route_seed=short.route_seed + 1, out=str(tmp_path / "c" / "test"))
    run_units([other], progress=False)
    assert (tmp_path / "c" / "test" / "frames.csv").read_bytes() != (a / "frames.csv").read_bytes()


@pytest.mark.parametrize("block, says", [
    ("{lateral_sigma: -0.1}", "field 'test_motion', field 'lateral_sigma': must be at least 0.0, got -0.1"),
    ("{spacing: [1.2, 0.3]}", "field 'test_motion', field 'spacing': low 1.2 exceeds high 0.3"),
    ("{spacing: [0.3]}", "field 'test_motion', field 'spacing': expected 2 finite numbers"),
    ("{look_amplitude: 120}", "field 'test_motion', field 'look_amplitude': must be at most 90.0, got 120"),
    ("{lateral_sigm: 0.2}", "field 'test_motion', field 'lateral_sigm': unknown field"),
    ("[0.3]", "field 'test_motion': expected a JSON object, got list"),
])
def test_bad_values_are_one_line_naming_the_recipe_and_the_field(tmp_path, block, says):
    recipe = _with_motion(tmp_path, block)
    with pytest.raises(InputError, match="tiny.yaml"):
        load_generator(recipe)
    r = run("generate", str(recipe), "--out", str(tmp_path / "split"), "--quiet")
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1
    assert f"tiny.yaml: {says}" in r.stderr, r.stderr
    assert not (tmp_path / "split").exists()
