"""A pitched camera (a test platform's, routes/motion.py): poses (x, y, z, yaw, pitch) turn the whole
camera about its left axis — views, lens composition and chunk culling alike."""

import math

import numpy as np
import pytest

from topobench_sim.render.lens import View, camera_axes, view_pose
from topobench_sim.world import Condition, SceneRecipe, build_world
from tests.conftest import plain_camera


def test_pitch_turns_the_camera_about_its_left_axis():
    axes = camera_axes(0.5, math.radians(20))
    forward, left, up = axes.T
    c = math.cos(math.radians(20))
    np.testing.assert_allclose(forward, [c * math.cos(0.5), c * math.sin(0.5), math.sin(math.radians(20))])  # 20° up
    np.testing.assert_allclose(left, [-math.sin(0.5), math.cos(0.5), 0.0], atol=1e-12)  # the axis it turns about
    np.testing.assert_allclose(axes.T @ axes, np.eye(3), atol=1e-12)
    front = View("front", 0.0, 0.0, 75.0, 8, 6)
    assert np.array_equal(view_pose(front, 1, 2, 1.3, 0.5), view_pose(front, 1, 2, 1.3, 0.5, 0.0))
    # A fisheye's left face of a pitched camera still looks along the axis the camera turns about.
    side = view_pose(View("left", math.pi / 2, 0.0, 90.0, 8, 8), 0, 0, 1.3, 0.0, math.radians(-30))
    np.testing.assert_allclose(-side[:3, 2], [0.0, 1.0, 0.0], atol=1e-12)


def test_habitat_rotations_agree_with_the_camera_axes():
    from topobench_sim.render.habitat_backend import habitat_rotations

    def rotate(q, v):  # q = (x, y, z, w)
        u, w = np.array(q[:3]), q[3]
        return 2 * np.dot(u, v) * u + (w * w - np.dot(u, u)) * v + 2 * w * np.cross(u, v)

    for yaw, pitch in [(0.0, 0.0), (0.7, math.radians(-15)), (-2.0, math.radians(25))]:
        q = habitat_rotations(np.array([yaw]), np.array([pitch]))[0]
        fwd, _, up = camera_axes(yaw, pitch).T
        to_habitat = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])  # z-up (x, y, z) → (x, z, −y)
        np.testing.assert_allclose(rotate(q, np.array([0.0, 0.0, -1.0])), to_habitat @ fwd, atol=1e-12)
        np.testing.assert_allclose(rotate(q, np.array([0.0, 1.0, 0.0])), to_habitat @ up, atol=1e-12)


def test_a_camera_pitched_down_sees_the_floor_where_geometry_says():
    from topobench_sim.render import camera_model
    from topobench_sim.render.pyrender_backend import PyrenderRenderer

    world = build_world(SceneRecipe(name="p", layout="corridor", size=(16.0, 8.0), seed=2, rooms=4,
                                    furniture_density=0.0, style="procedural", camera=plain_camera(161, 121)))
    renderer = PyrenderRenderer(world, Condition("day"), camera_model(world.recipe.camera))
    y = world.plan.region("corridor-0").center[1]
    level, down, up = (renderer.render(np.array([[2.0, y, 1.3, 0.0, math.radians(p)]]), depth=True)
                       for p in (0.0, -30.0, 30.0))
    # The centre ray of a camera 1.3 m up pitched 30° down meets the floor 1.3 / sin 30° = 2.6 m away
    # (the ceiling at 2.6 m, 30° up, as far); level, it runs down the corridor much farther. (Within
    # 0.04 m: the renderer's pixel centres lie within half a pixel, 0.27° here, of the optical axis.)
    assert down[1][0][60, 80] == pytest.approx(2.6, abs=0.04)
    assert up[1][0][60, 80] == pytest.approx(2.6, abs=0.04)
    assert level[1][0][60, 80] > 6.0
    assert not np.array_equal(level[0][0], down[0][0])


@pytest.mark.parametrize("lens", ["pinhole", "fisheye"])
def test_culling_of_a_pitched_camera_hides_only_what_no_view_could_see(fixture_assets, lens):
    from dataclasses import replace

    from topobench_sim.render import camera_model
    from topobench_sim.render.lens import Lens
    from topobench_sim.render.pyrender_backend import PyrenderRenderer

    class Everything(PyrenderRenderer):
        def _cull(self, *args) -> None:  # the reference: every chunk drawn in every view
            for _, node in self.chunks:
                node.mesh.is_visible = True

    world = build_world(SceneRecipe(name="cat", layout="corridor", size=(24.0, 12.0), seed=5, rooms=6,
                                    furniture_density=0.9, camera=plain_camera(48, 36)))
    spec = world.recipe.camera if lens == "pinhole" else replace(world.recipe.camera, lens=Lens("fisheye", 185, circle=1.1))
    cam = camera_model(spec)
    poses = np.array([[x, y, z, yaw, math.radians(p)] for x, y, z in ((3.0, 6.0, 1.3), (20.0, 3.0, 0.45))
                      for yaw, p in ((0.0, -12.0), (2.0, 20.0), (-2.5, -40.0))])
    culled = PyrenderRenderer(world, Condition("day"), cam)
    assert len(culled.chunks) > 1
    hidden = 0
    for x, y, z, yaw, pitch in poses:
        for view in culled.views:
            culled._cull(x, y, z, yaw, view, pitch)
            hidden += sum(not node.mesh.is_visible for _, node in culled.chunks)
    assert hidden > 0  # culling still leaves chunks out
    pitched = culled.render(poses)
    for a, b in zip(pitched, Everything(world, Condition("day"), cam).render(poses)):
        assert np.array_equal(a, b)
    level = culled.render(poses[:, :4])
    assert all(not np.array_equal(a, b) for a, b in zip(pitched, level))
