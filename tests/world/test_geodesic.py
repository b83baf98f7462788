"""The geodesic oracle against a brute-force search over the same moves, and against geometry."""

import heapq
import math

import numpy as np
import pytest

from topobench_sim.world import GeodesicOracle, build_world, load_recipe
from topobench_sim.world.geodesic import MOVES

from .test_recipe import SCENES


def brute_force(free: np.ndarray, start: tuple[int, int], res: float) -> np.ndarray:
    """Plain Dijkstra with a heap over (row, col) cells, checking each move's swept cells."""
    ny, nx = free.shape
    dist = np.full((ny, nx), np.inf)
    dist[start] = 0.0
    heap = [(0.0, start)]
    while heap:
        d, (r, c) = heapq.heappop(heap)
        if d > dist[r, c]:
            continue
        for dx, dy, swept in MOVES:
            cells = [(r + dy, c + dx)] + [(r + sy, c + sx) for sx, sy in swept]
            if all(0 <= rr < ny and 0 <= cc < nx and free[rr, cc] for rr, cc in cells):
                nd = d + math.hypot(dx, dy) * res
                if nd < dist[r + dy, c + dx] - 1e-12:
                    dist[r + dy, c + dx] = nd
                    heapq.heappush(heap, (nd, (r + dy, c + dx)))
    return dist


def test_matches_brute_force_on_a_grid_with_obstacles():
    rng = np.random.default_rng(5)
    free = rng.random((18, 25)) > 0.25
    free[0, 0] = True
    oracle = GeodesicOracle(free, res=0.2)
    want = brute_force(free, (0, 0), 0.2)
    got = oracle.distances(np.array([[0.1, 0.1]]), oracle.cell_xy(np.arange(free.size)))[0].reshape(free.shape)
    got = np.where(free, got, np.inf)
    np.testing.assert_allclose(np.where(np.isfinite(want), got, 0), np.where(np.isfinite(want), want, 0), atol=1e-9)
    assert np.array_equal(np.isinf(got), np.isinf(want))


def test_open_space_distance_is_within_three_percent_of_euclidean():
    oracle = GeodesicOracle(np.ones((60, 90), bool))
    rng = np.random.default_rng(0)
    a, b = rng.uniform(0.5, 5.5, (40, 2)) * [1.5, 1], rng.uniform(0.5, 5.5, (40, 2)) * [1.5, 1]
    ca, cb = oracle.cell_xy(oracle.cell(a)), oracle.cell_xy(oracle.cell(b))
    d = np.diag(oracle.distances(a, b))
    e = np.hypot(*(ca - cb).T)
    assert np.all(d >= e - 1e-9) and np.all(d <= 1.03 * e + 1e-9)


def test_a_wall_forces_the_way_round():
    free = np.ones((40, 40), bool)
    free[0:30, 20] = False  # a wall from the bottom up to y = 3 m at x = 2 m
    oracle = GeodesicOracle(free)
    d = oracle.distances(np.array([[1.0, 0.5]]), np.array([[3.0, 0.5]]))[0, 0]
    assert d > 2 * math.hypot(1.0, 2.55)  # over the top of the wall, not through it
    path = oracle.path(np.array([1.0, 0.5]), np.array([3.0, 0.5]))
    assert path[:, 1].max() >= 3.0
    assert np.sum(np.hypot(*np.diff(path, axis=0).T)) == pytest.approx(d, rel=1e-9)


@pytest.mark.parametrize("recipe", SCENES, ids=lambda p: p.stem)
def test_every_region_of_every_shipped_world_is_reachable(recipe):
    # On every storey of a building, from every other (through the lift): each region a tour visits,
    # by the region's own free cells (a centre the oracle would snap elsewhere does not count).
    from topobench_sim.world.storeys import build_building, building_oracle

    building = build_building(load_recipe(recipe))
    oracle = building_oracle(building)
    regions = building.region_ids(toured=True)
    cam = building.recipe.camera.height_m
    points = np.array([[*building.centre(r)[1], building.base_z(building.centre(r)[0]) + cam] for r in regions])
    assert np.isfinite(oracle.distances(points)).all()
    lab = building.plan.labels()
    for k, world in enumerate(building.storeys):
        for i, r in enumerate(building.plan.regions):
            if r.kind not in ("stair",):
                assert (world.free & (lab == i)).any(), (k, r.id)


@pytest.mark.parametrize("recipe", SCENES, ids=lambda p: p.stem)
def test_other_seeds_of_every_shipped_recipe_stay_connected(recipe):
    # World variants (generate's later rounds) use other seeds: no furniture may cut a region off.
    from dataclasses import replace

    base = load_recipe(recipe)
    for seed in range(6):
        world = build_world(replace(base, seed=1000 + 37 * seed))
        centres = np.array([r.center for r in world.plan.regions])
        assert np.isfinite(GeodesicOracle(world.free).distances(centres[:1], centres)).all(), seed


@pytest.mark.parametrize("scene", SCENES[:2], ids=lambda p: p.stem)
def test_the_floor_graph_is_symmetric_so_a_directed_search_is_exact(scene):
    from topobench_sim.world.geodesic import grid_graph

    world = build_world(load_recipe(scene))
    g = grid_graph(world.free)
    assert g.shape == (world.free.sum(),) * 2 and (g != g.T).nnz == 0
