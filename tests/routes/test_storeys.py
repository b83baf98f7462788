"""Routes that change floor through the lift: walking in, the ride with the doors shut, walking out;
no planar motion across the ride (the robot turns in place), time running on, odometry continuous —
planned, and driven as a second robot would on every floor's walked stretches."""

import hashlib
import math

import numpy as np
import pytest

from topobench_sim.records import OdometryNoise
from topobench_sim.routes import RouteSpec, noisy_step, relative_step
from topobench_sim.routes.motion import TestMotion
from topobench_sim.routes.storeys import plan_storey_route, storey_tour
from topobench_sim.world.core import DOOR_TIME, LIFT_ID, LIFT_SPEED
from topobench_sim.world.storeys import build_building

from tests.routes.test_motion import _clearance_brute_force
from tests.world.test_storeys import H, two_storeys

SPACING = 0.5


@pytest.fixture(scope="module")
def building():
    return build_building(two_storeys())


@pytest.fixture(scope="module")
def route(building):
    return plan_storey_route(building, RouteSpec(("s0/room-0", "s0/corridor-1", "s1/corridor-2", "s1/room-5"), SPACING,
                                                 seed=3))


def test_the_robot_walks_into_the_car_rides_with_the_doors_shut_and_walks_out(building, route):
    ride = np.flatnonzero(route.riding)
    assert len(ride) >= 3 and np.all(np.diff(ride) == 1)  # one ride, three keyframes or more
    before, after = ride[0] - 1, ride[-1] + 1
    car = building.lift_xy()
    for i in (before, *ride, after):  # standing in the middle of the car
        assert np.allclose(route.route.xy[i], car)
        assert route.route.regions[i].endswith("/" + LIFT_ID)
    assert route.storey[before] == 0 and route.storey[after] == 1
    z = route.floor_z[before:after + 1]
    assert z[0] == 0.0 and z[-1] == H and np.all(np.diff(z) > 0) and np.all((z[1:-1] > 0) & (z[1:-1] < H))
    assert np.all(route.route.s[before:after + 1] == route.route.s[before])  # the robot does not travel
    # The stop takes the doors closing, the travel and the doors opening; time runs on throughout.
    assert route.t[after] - route.t[before] == pytest.approx(2 * DOOR_TIME + H / LIFT_SPEED)
    assert np.all(np.diff(route.t) > 0)
    # It turns round to face the doors, done by the ride's last keyframe.
    turn = math.atan2(math.sin(route.route.yaw[after] - route.route.yaw[before]),
                      math.cos(route.route.yaw[after] - route.route.yaw[before]))
    assert abs(turn) > math.radians(120)
    assert route.route.yaw[ride[-1]] == pytest.approx(route.route.yaw[after], abs=1e-9)


def test_odometry_across_the_ride_is_a_turn_in_place_and_never_a_jump(route):
    xy, yaw = route.route.xy, route.route.yaw
    steps = np.array([relative_step(xy[i - 1], yaw[i - 1], xy[i], yaw[i]) for i in range(1, len(xy))])
    assert np.hypot(steps[:, 0], steps[:, 1]).max() <= SPACING + 1e-6  # no teleport in x, y anywhere
    ride = np.flatnonzero(route.riding)
    across = steps[ride[0] - 1:ride[-1] + 1]  # from walking in to walking out
    assert np.all(across[:, :2] == 0.0) and np.all(np.abs(across[:, 2]) > 0)
    # What the split's odometry reads there: the noise floor of a standstill, no planar motion.
    noise = OdometryNoise()
    for i in range(ride[0], ride[-1] + 2):
        dx, dy, _ = noisy_step(xy[i - 1], yaw[i - 1], xy[i], yaw[i], noise, (0, i - 1, i))
        assert math.hypot(dx, dy) <= 6 * noise.trans_floor


def test_a_tour_visits_a_storey_at_a_time_and_rides_once_per_change(building):
    regions = building.region_ids(toured=True)
    tour = storey_tour(building, regions, "s1/room-2")
    storeys = [int(r[1]) for r in tour]
    assert sorted(tour) == sorted(regions) and storeys[0] == 1
    assert sum(a != b for a, b in zip(storeys, storeys[1:])) == 1
    assert not any(r.endswith(("/lift", "/stair")) for r in tour)  # the lift is ridden, not toured
    route = plan_storey_route(building, RouteSpec(tour, SPACING, seed=1))
    rides = np.flatnonzero(np.diff(route.riding.astype(int)) == 1)
    assert len(rides) == 1


def test_a_waypoint_without_its_storey_is_one_line(building):
    from topobench_sim.errors import InputError

    with pytest.raises(InputError, match="not a waypoint of this building"):
        plan_storey_route(building, RouteSpec(("room-0", "s1/room-0"), SPACING))


# A test tour driven as a second robot would (routes/motion.py) through the same building: the motion
# model on every walked stretch of both floors, the ride as a planned route's.
MOTION = TestMotion(lateral_sigma=0.4, lateral_length=3.0, clearance=0.1, camera_height=0.5, pitch=-10.0)
WAYPOINTS = ("s0/room-0", "s0/corridor-1", "s1/corridor-2", "s1/room-5")


@pytest.fixture(scope="module")
def driven(building):
    return plan_storey_route(building, RouteSpec(WAYPOINTS, SPACING, seed=3), MOTION)


def test_a_planned_building_route_is_what_it_was_before_test_tours_could_ride(route):
    # Digest of the route above computed on the storeys branch before the merge (commit 24ca3a3).
    r = route
    digest = hashlib.sha256(np.concatenate([r.route.xy.ravel(), r.route.yaw, r.route.s, r.t, r.floor_z,
                                            r.storey.astype(float), r.riding.astype(float)]).tobytes()).hexdigest()
    assert digest == "577e944e824bd5d8065d0d4fb279809b5189235b2fea89518b84a2d2d3595286"
    assert r.route.t is None and r.route.trace is None and r.trace_storey is None


def test_a_driven_tour_keeps_clear_on_both_floors_and_leaves_the_planned_line_on_each(building, route, driven):
    for k in (0, 1):
        walk = ~driven.riding & (driven.storey == k)
        line = driven.route.trace[driven.trace_storey == k]
        assert walk.sum() > 10 and len(line) > 10
        free = building.storeys[k].free
        assert np.all(_clearance_brute_force(free, driven.route.xy[walk]) >= MOTION.clearance - 1e-9)
        assert np.all(_clearance_brute_force(free, line) >= MOTION.clearance - 1e-9)  # between keyframes too
        planned = route.route.xy[~route.riding & (route.storey == k)]
        off = np.min(np.linalg.norm(driven.route.xy[walk][:, None] - planned[None], axis=2), axis=1)
        assert off.max() > 0.15  # beside the planned line on this floor too


def test_a_driven_tour_rides_as_a_planned_one_and_never_jumps(building, driven):
    r, car = driven.route, building.lift_xy()
    ride = np.flatnonzero(driven.riding)
    before, after = ride[0] - 1, ride[-1] + 1
    for i in (before, *ride, after):  # walked to the car's centre, no offset inside the car
        assert np.array_equal(r.xy[i], car) and r.regions[i].endswith("/" + LIFT_ID)
    assert driven.storey[before] == 0 and driven.storey[after] == 1
    assert np.all(r.s[before:after + 1] == r.s[before])
    # Walking keyframes at the motion's rate; the stop adds its own time, keyframes as a planned ride's.
    dt = np.diff(driven.t)
    walking = ~(driven.riding[1:] | driven.riding[:-1])
    np.testing.assert_allclose(dt[walking], 1.0 / MOTION.rate, rtol=0, atol=1e-9)
    assert driven.t[after] - driven.t[before] == pytest.approx(2 * DOOR_TIME + H / LIFT_SPEED)
    assert np.all(dt > 0) and np.array_equal(r.t, driven.t)
    # No planar jump anywhere: every step within the motion's spacing; across the ride none at all.
    steps = np.array([relative_step(r.xy[i - 1], r.yaw[i - 1], r.xy[i], r.yaw[i]) for i in range(1, len(r.s))])
    assert np.hypot(steps[:, 0], steps[:, 1]).max() <= MOTION.spacing[1] + 1e-6
    assert np.all(steps[before:after, :2] == 0.0)
    # Odometry (as a split derives it, here noise-free) runs on across the ride: integrated, the steps
    # give back every pose, on both floors.
    x, y, th = r.xy[0, 0], r.xy[0, 1], r.yaw[0]
    for i in range(1, len(r.s)):
        dx, dy, dth = noisy_step(r.xy[i - 1], r.yaw[i - 1], r.xy[i], r.yaw[i], OdometryNoise(0, 0, 0, 0), (0, i))
        x, y, th = x + math.cos(th) * dx - math.sin(th) * dy, y + math.sin(th) * dx + math.cos(th) * dy, th + dth
        assert math.hypot(x - r.xy[i, 0], y - r.xy[i, 1]) < 1e-9
        assert abs(math.atan2(math.sin(th - r.yaw[i]), math.cos(th - r.yaw[i]))) < 1e-9


def test_a_driven_tour_carries_its_camera_onto_every_floor(building, driven):
    from topobench_sim.render.storeys import storey_frames

    assert driven.route.height == MOTION.camera_height and driven.route.pitch == pytest.approx(math.radians(-10))
    z = np.array([f.z for f in storey_frames(building, driven)])
    np.testing.assert_allclose(z, driven.floor_z + MOTION.camera_height, atol=1e-6)
    again = plan_storey_route(building, RouteSpec(WAYPOINTS, SPACING, seed=3), MOTION)
    assert np.array_equal(again.route.xy, driven.route.xy) and np.array_equal(again.t, driven.t)
