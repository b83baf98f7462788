"""Rendering a building route: one scene per storey and one for the shut car; the floors of an exact
building look the same, a ride is seen inside the car with its doors shut (not the landing), and
`topobench world render` writes z = the storey's base plus the camera's height."""

from pathlib import Path

import numpy as np
import pytest

from topobench_sim.io.traversal import read_traversal
from topobench_sim.render.backends import get_renderer
from topobench_sim.render.base import camera_model
from topobench_sim.render.storeys import render_storey_route, scene_runs
from topobench_sim.routes import RouteSpec
from topobench_sim.routes.storeys import plan_storey_route
from topobench_sim.world import Condition
from topobench_sim.world.core import CORE_ID
from topobench_sim.world.storeys import build_building

from tests.conftest import topobench as run
from tests.world.test_storeys import CAM, H, two_storeys


@pytest.fixture(scope="module")
def building():
    return build_building(two_storeys())


def _render(world, building, poses):
    cam = camera_model(building.recipe.camera)
    return get_renderer("pyrender", world, Condition(), cam).render(np.asarray(poses, float))


def test_the_floors_of_an_exact_building_look_the_same_and_a_ride_is_seen_in_the_shut_car(building):
    lobby = building.plan.region(CORE_ID).center
    car = building.lift_xy()
    facing_doors = np.arctan2(lobby[1] - car[1], lobby[0] - car[0])  # from the car out to the landing
    look = [(lobby[0], lobby[1], CAM, 0.3), (car[0], car[1], CAM, facing_doors)]
    down, up = _render(building.storeys[0], building, look), _render(building.storeys[1], building, look)
    assert np.array_equal(down[0], up[0]) and np.array_equal(down[1], up[1])
    shut = _render(building.car, building, look[1:])[0]
    assert np.abs(shut.astype(int) - down[1].astype(int)).mean() > 10  # doors shut, not the open landing


def test_a_route_renders_each_run_in_its_storeys_scene_or_the_car(building):
    route = plan_storey_route(building, RouteSpec(("s0/corridor-1", "s0/core", "s1/core"), 0.5, seed=2))
    runs = scene_runs(route)
    assert [k for k, _, _ in runs] == [0, "car", 1]
    images, _ = render_storey_route(building, route, Condition())
    assert len(images) == len(route)
    for key, start, stop in runs:
        world = building.car if key == "car" else building.storeys[key]
        poses = np.column_stack([route.route.xy[start:stop], np.full(stop - start, CAM), route.route.yaw[start:stop]])
        alone = _render(world, building, poses)
        assert all(np.array_equal(a, b) for a, b in zip(images[start:stop], alone))  # the camera effects are off


BUILDING = ("name: b\nlayout: corridor\nsize: [16, 9]\nseed: 1\nrooms: 4\nstyle: procedural\n"
            "camera: {width: 48, height: 36, lens: {kind: pinhole}, effects: off}\n"
            "storeys: 2\ncore: room-3\nunmapped: ['s1/*']\n")


def test_world_render_writes_the_storeys_heights(tmp_path):
    scene = tmp_path / "b.yaml"
    scene.write_text(BUILDING)
    out = tmp_path / "trav"
    r = run("world", "render", str(scene), "--route", "s0/room-0,s1/room-2", "--out", str(out))
    assert r.returncode == 0, r.stderr
    frames = read_traversal(Path(out)).frames
    z = np.array([f.z for f in frames])
    assert z[0] == CAM and z[-1] == CAM + H and ((z > CAM) & (z < CAM + H)).sum() >= 3
    assert np.all(np.diff([f.t for f in frames]) > 0) and np.all(np.diff([f.s for f in frames]) >= 0)


def test_world_render_and_preview_drive_a_test_tour_through_the_storeys(tmp_path):
    scene, motion = tmp_path / "b.yaml", tmp_path / "gen.yaml"
    scene.write_text(BUILDING)
    motion.write_text("name: m\nseed: 1\nscenes: [b.yaml]\ncases: {A+P: 1}\n"
                      "test_motion: {camera_height: 0.6, pitch: -10}\n")
    out = tmp_path / "trav"
    r = run("world", "render", str(scene), "--route", "s0/room-0,s1/room-2", "--test-motion", str(motion),
            "--out", str(out), "--quiet")
    assert r.returncode == 0, r.stderr
    assert " in " in r.stdout  # the driven tour's duration
    trav = read_traversal(Path(out))
    z, t = np.array([f.z for f in trav.frames]), np.array([f.t for f in trav.frames])
    walking = np.isclose(z, 0.6) | np.isclose(z, 0.6 + H)
    assert z[0] == 0.6 and z[-1] == pytest.approx(0.6 + H) and (~walking).sum() >= 3  # its own camera, on both floors
    assert np.allclose(np.diff(t)[walking[1:] & walking[:-1]], 1.0) and np.all(np.diff(t) > 0)
    assert trav.meta.camera["pitch_deg"] == -10.0
    r = run("world", "preview", str(scene), "--route", "s0/room-0,s1/room-2", "--test-motion", "--out",
            str(tmp_path / "map.png"))
    assert r.returncode == 0 and (tmp_path / "map.png").stat().st_size > 10_000, r.stderr
