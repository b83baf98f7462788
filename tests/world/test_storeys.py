"""Buildings of several storeys: floors built to one plan around a core, each above the ground a copy
at its own fidelity; route distance between floors through the lift, within a floor today's."""

from dataclasses import replace

import numpy as np
import pytest
from scipy.sparse import block_diag, csr_matrix
from scipy.sparse.csgraph import dijkstra

from topobench_sim.world import GeodesicOracle, SceneRecipe, build_world
from topobench_sim.world.core import CAR_D, CAR_W, CORE_ID, LIFT_ID, STAIR_ID
from topobench_sim.world.geodesic import grid_graph
from topobench_sim.world.storeys import build_building, building_oracle, storey_grid

from tests.conftest import plain_camera

H = 3.9  # the storey height of the fixture
CAM = 1.3


def two_storeys(**kw) -> SceneRecipe:
    """A 24 × 9 m corridor of six offices, two storeys, the core in place of room-3."""
    base = dict(name="t2", layout="corridor", size=(24.0, 9.0), seed=3, rooms=6, style="procedural", storeys=2,
                storey_height_m=H, core="room-3", storey_fidelity=(1.0,), unmapped=("s1/*",),
                camera=plain_camera(64, 48))
    base.update(kw)
    return SceneRecipe(**base)


@pytest.fixture(scope="module")
def building():
    return build_building(two_storeys())


def test_every_storey_is_built_to_one_plan_with_the_core_at_the_same_place(building):
    assert len(building.storeys) == 2
    plans = [w.plan for w in building.storeys]
    assert plans[0] == plans[1] and building.car.plan.regions == (plans[0].region(LIFT_ID),)
    ids = [r.id for r in plans[0].regions]
    assert "room-3" not in ids and {CORE_ID, LIFT_ID, STAIR_ID} <= set(ids)
    lift = plans[0].region(LIFT_ID)
    assert (round(lift.width, 6), round(lift.depth, 6)) == (CAR_W, CAR_D)
    lab = plans[0].labels()
    stair = lab == ids.index(STAIR_ID)
    assert not building.storeys[0].free[stair].any()  # nobody walks into the stair
    assert building.storeys[0].free[lab == ids.index(LIFT_ID)].any()  # the robot stands in the car
    # The car seen during a ride has its doors shut: the car's fittings and two leaves.
    kinds = sorted(e.kind for e in building.car.elements)
    assert kinds == ["lift-car", "lift-door"]


def test_an_exact_storey_is_a_copy_and_a_less_faithful_one_changes_its_share(building):
    e0, e1 = building.storeys[0].elements, building.storeys[1].elements
    assert e0 == e1 and building.storeys[0].region_materials == building.storeys[1].region_materials
    half = build_building(two_storeys(storey_fidelity=(0.5,)))
    a, b = {e.id: e for e in half.storeys[0].elements}, {e.id: e for e in half.storeys[1].elements}
    fixed = {e.id for e in half.storeys[0].elements if e.kind.startswith(("lift", "fire"))}
    assert all(a[i] == b[i] for i in fixed)  # the car and its doors are the same on every floor
    items = [i for i in a if i not in fixed]
    changed = sum(a[i] != b.get(i) for i in items)
    regions = [r.id for r in half.plan.regions if r.id != LIFT_ID]
    m0, m1 = half.storeys[0].region_materials, half.storeys[1].region_materials
    slots = sum(m0[r][s] != m1[r][s] for r in regions for s in ("floor", "wall"))
    units = len(items) + 2 * len(regions)
    assert changed + slots == round(0.5 * units)  # every change of the procedural style shows


def test_a_single_storey_recipe_builds_the_world_it_always_did():
    recipe = replace(two_storeys(), storeys=1, core="", storey_fidelity=(), unmapped=())
    b = build_building(recipe)
    w = build_world(recipe)
    assert not b.multi and b.storeys[0].elements == w.elements and np.array_equal(b.storeys[0].free, w.free)
    assert b.region_ids() == [r.id for r in w.plan.regions]


def _combined_graph(building):
    """The brute-force oracle: both storeys' grid graphs in one graph, each car cell joined to the same
    cell of the other storey by an edge of the storey height."""
    frees = [w.free for w in building.storeys]
    graphs = [grid_graph(f) for f in frees]
    nodes = [np.full(f.size, -1) for f in frees]
    for n, f in zip(nodes, frees):
        n[np.flatnonzero(f)] = np.arange(f.sum())
    g = block_diag(graphs).tocsr()
    lab = building.plan.labels()
    lift = np.flatnonzero((lab == [r.id for r in building.plan.regions].index(LIFT_ID)).ravel() & frees[0].ravel()
                          & frees[1].ravel())
    a, b = nodes[0][lift], nodes[1][lift] + graphs[0].shape[0]
    up = csr_matrix((np.full(len(lift), H), (a, b)), shape=g.shape)
    return g + up + up.T, nodes, graphs[0].shape[0]


def test_route_distance_between_floors_runs_through_the_lift_and_matches_one_joined_graph(building):
    oracle = building_oracle(building)
    g, nodes, offset = _combined_graph(building)
    pts = np.array([[2.0, 7.0], [12.0, 5.0], [20.0, 2.0], [12.0, 2.3]])
    a = np.vstack([np.column_stack([pts, np.full(len(pts), CAM)]), np.column_stack([pts, np.full(len(pts), CAM + H)])])
    d = oracle.distances(a)
    cells = np.r_[nodes[0][GeodesicOracle(building.storeys[0].free).cell(pts)],
                  nodes[1][GeodesicOracle(building.storeys[1].free).cell(pts)] + offset]
    brute = dijkstra(g, directed=False, indices=cells)[:, cells]
    assert np.allclose(d, brute, rtol=0, atol=1e-9)
    n = len(pts)
    same_xy = np.diag(d[:n, n:])
    assert np.isfinite(same_xy).all() and (same_xy > H).all()  # the same x, y on the other floor: via the car
    # Within a floor, exactly the floor's own geodesic (today's oracle).
    assert np.array_equal(d[:n, :n], GeodesicOracle(building.storeys[0].free).distances(pts))
    assert np.array_equal(d[n:, n:], GeodesicOracle(building.storeys[1].free).distances(pts))


def test_a_point_mid_ride_reaches_either_floor_by_riding(building):
    oracle = building_oracle(building)
    car = building.lift_xy()
    lobby = np.array(building.plan.region(CORE_ID).center)
    ride = np.r_[car, CAM + 1.0]
    floors = np.array([np.r_[lobby, CAM], np.r_[lobby, CAM + H], np.r_[car, CAM + 2.5]])
    d = oracle.distances(ride[None], floors)[0]
    walk = GeodesicOracle(building.storeys[0].free).distances(car[None], lobby[None])[0, 0]
    assert d == pytest.approx([1.0 + walk, H - 1.0 + walk, 1.5], abs=0.15)  # 0.15: cells of the car
    assert np.allclose(oracle.distances(floors), oracle.distances(floors).T)


def test_the_oracle_of_a_building_is_rebuilt_the_same(building):
    g1, g2 = storey_grid(building), storey_grid(build_building(two_storeys()))
    assert g1.levels == (CAM, CAM + H) and all(np.array_equal(a, b) for a, b in zip(g1.frees, g2.frees))


def test_a_test_platforms_lower_camera_stands_on_its_floor_and_route_searches_reuse_in_3d(building):
    # A test robot whose camera is mounted 0.5 m up (not the scene's 1.3 m) walks the same floors: its
    # points, in the car too, stand on their storey — the same route distances as the scene camera's.
    from topobench_sim.ambiguity.rederive import oracle_route
    from topobench_sim.ambiguity.window import Poses

    low = building_oracle(building, cameras=(0.5,))
    car = building.lift_xy()
    pts = np.array([[2.0, 7.0], [12.0, 5.0], car])
    scene = np.vstack([np.column_stack([pts, np.full(3, z)]) for z in (CAM, CAM + H)])
    robot = scene - np.array([0.0, 0.0, CAM - 0.5])
    assert np.array_equal(low.distances(robot, scene), building_oracle(building).distances(scene))
    mid = np.r_[car, CAM + 1.0]  # mid-ride, 1 m above the ground floor's level (as the scene camera's)
    assert low.distances(mid[None], robot[[2, 5]])[0] == pytest.approx([1.0, H - 1.0], abs=1e-9)
    # Without being told, a point off the car is still on the floor whose level is nearest.
    assert np.array_equal(building_oracle(building).distances(robot[:2], scene[:2]), low.distances(scene[:2]))
    # The route function that reuses its searches answers as the direct one, on x, y, z points.
    targets = np.vstack([scene, robot])
    direct, reusing = oracle_route(low), oracle_route(low, targets)
    prior = Poses(targets[:, :2], np.zeros(len(targets)), targets[:, 2])
    for members in ((0,), (3, 7), (11,)):
        np.testing.assert_array_equal(reusing(prior, members), direct(prior, members))
