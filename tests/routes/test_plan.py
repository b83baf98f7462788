"""Routes: keyframes at a fixed travelled distance, on free space, heading along the path; odometry."""

import math

import numpy as np

from topobench_sim.routes import OdometryNoise, RouteSpec, noisy_step, plan_route
from topobench_sim.world import GeodesicOracle, SceneRecipe, build_world


def _world():
    return build_world(SceneRecipe(name="t", layout="corridor", size=(24.0, 10.0), seed=3, rooms=6, style="procedural"))


def test_keyframes_every_spacing_metres_on_free_cells_heading_forward():
    world = _world()
    oracle = GeodesicOracle(world.free)
    route = plan_route(world, oracle, RouteSpec(("room-0", "corridor-0", "corridor-2", "room-5"), spacing=0.5,
                                                heading_jitter_deg=0.0))
    np.testing.assert_allclose(np.diff(route.s), 0.5)
    steps = np.hypot(*np.diff(route.xy, axis=0).T)
    assert np.all(steps <= 0.5 + 1e-9) and np.all(steps > 0.3)
    cells = oracle.cell(route.xy)
    assert world.free.ravel()[cells].all()
    motion = np.arctan2(*np.diff(route.xy, axis=0).T[::-1])
    err = np.angle(np.exp(1j * (route.yaw[1:] - motion)))
    assert np.median(np.abs(err)) < math.radians(10)
    assert route.regions[0] == "room-0" and route.regions[-1] == "room-5"
    # The route is not much longer than the geodesic between its ends through the waypoints.
    legs = sum(oracle.distances(np.array([world.plan.region(a).center]), np.array([world.plan.region(b).center]))[0, 0]
               for a, b in [("room-0", "corridor-0"), ("corridor-0", "corridor-2"), ("corridor-2", "room-5")])
    assert route.s[-1] <= legs * 1.02


def test_same_seed_same_route_jitter_changes_with_seed():
    world = _world()
    oracle = GeodesicOracle(world.free)
    a = plan_route(world, oracle, RouteSpec(("room-0", "room-5"), seed=1))
    b = plan_route(world, oracle, RouteSpec(("room-0", "room-5"), seed=1))
    c = plan_route(world, oracle, RouteSpec(("room-0", "room-5"), seed=2))
    assert np.array_equal(a.yaw, b.yaw) and not np.array_equal(a.yaw, c.yaw)
    np.testing.assert_array_equal(a.xy, c.xy)  # jitter turns the camera, not the path


def test_noise_free_odometry_integrates_back_to_the_poses():
    rng = np.random.default_rng(0)
    yaw = np.cumsum(rng.normal(0, 0.2, 30))
    xy = np.cumsum(np.stack([np.cos(yaw), np.sin(yaw)], 1) * 0.5, axis=0)
    steps = [noisy_step(xy[i - 1], yaw[i - 1], xy[i], yaw[i], OdometryNoise(0, 0, 0, 0), (0, i)) for i in range(1, 30)]
    x, y, th = xy[0, 0], xy[0, 1], yaw[0]
    for dx, dy, dth in steps:
        x, y, th = x + math.cos(th) * dx - math.sin(th) * dy, y + math.sin(th) * dx + math.cos(th) * dy, th + dth
    assert math.hypot(x - xy[-1, 0], y - xy[-1, 1]) < 1e-9
    assert abs(math.remainder(th - yaw[-1], 2 * math.pi)) < 1e-9


def test_odometry_noise_has_the_configured_spread():
    n = 4000
    xy = np.stack([np.arange(n) * 0.5, np.zeros(n)], 1)
    yaw = np.zeros(n)
    noise = OdometryNoise(trans=0.04, trans_floor=0.0, rot=0.0, rot_floor=0.01)
    steps = np.array([noisy_step(xy[i - 1], yaw[i - 1], xy[i], yaw[i], noise, (3, i)) for i in range(1, n)])
    assert abs(np.std(steps[:, 0] - 0.5) - 0.02) < 0.002
    assert abs(np.std(steps[:, 2]) - 0.01) < 0.001
    # The same step under the same seed is the same reading (every case that holds it sees it alike).
    assert noisy_step(xy[0], 0.0, xy[1], 0.0, noise, (3, 1)) == tuple(steps[0])
