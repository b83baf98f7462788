"""Routes that change floor through the lift: walking in, the ride with the doors shut, walking out;
no planar motion across the ride (the robot turns in place), time running on, odometry continuous."""

import math

import numpy as np
import pytest

from topobench_sim.records import OdometryNoise
from topobench_sim.routes import RouteSpec, noisy_step, relative_step
from topobench_sim.routes.storeys import plan_storey_route, storey_tour
from topobench_sim.world.core import DOOR_TIME, LIFT_ID, LIFT_SPEED
from topobench_sim.world.storeys import build_building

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
