"""Test tours driven as a second robot would (routes/motion.py): beside the planned line but on free
floor with clearance, the lateral offset's σ and correlation length as asked, keyframe spacing in its
range with s the driven length, look-around within its amplitude, the same seed the same drive."""

import math
from pathlib import Path

import numpy as np
import pytest

from topobench_sim.routes import RouteSpec, plan_route
from topobench_sim.routes.motion import TestMotion, drive, drive_route
from topobench_sim.routes.plan import planned_path
from topobench_sim.world import GeodesicOracle, build_world, load_recipe
from topobench_sim.world.layouts import RES
from tests.conftest import write_tiny_recipe


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    """The tiny corridor world (furnished: desks, cabinets, chairs beside the route) and its oracle."""
    scene = write_tiny_recipe(tmp_path_factory.mktemp("tiny")).parent / "scenes" / "tiny-corridor.yaml"
    world = build_world(load_recipe(scene))
    return world, GeodesicOracle(world.free)


TOUR = ("room-0", "corridor-0", "room-1", "corridor-0", "corridor-1", "room-2", "corridor-1", "room-3",
        "corridor-1", "corridor-2", "room-4", "corridor-2", "room-5")  # into every room of the tiny world


def _clearance_brute_force(free: np.ndarray, xy: np.ndarray) -> np.ndarray:
    """For each point: −1 if its cell is not walkable, else the distance (m) from its cell's centre to
    the nearest non-walkable cell's centre, less half a cell — searched over every such cell."""
    blocked = np.argwhere(~free)  # (row, col)
    out = []
    for x, y in xy:
        r, c = int(math.floor(y / RES)), int(math.floor(x / RES))
        if not free[r, c]:
            out.append(-1.0)
            continue
        out.append(float(np.min(np.hypot(blocked[:, 0] - r, blocked[:, 1] - c))) * RES - RES / 2)
    return np.array(out)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_driven_tour_leaves_the_planned_line_but_keeps_clear_of_walls_and_furniture(tiny, seed):
    world, oracle = tiny
    assert sum(e.kind not in ("door", "window") for e in world.elements) > 10  # furniture to keep clear of
    motion = TestMotion(lateral_sigma=0.4, lateral_length=3.0, clearance=0.1)
    spec = RouteSpec(TOUR, seed=seed)
    route = drive_route(world, oracle, spec, motion)
    clear = _clearance_brute_force(world.free, route.xy)
    assert np.all(clear >= motion.clearance - 1e-9), clear.min()
    # Between keyframes too: the driven line (every 0.05 m) never crosses a blocked cell.
    d = drive(planned_path(world, oracle, spec), world.free, motion, (seed, 1))
    assert np.all(_clearance_brute_force(world.free, d.line) >= motion.clearance - 1e-9)
    fine = np.concatenate([a + np.linspace(0, 1, 11)[:, None] * (b - a) for a, b in zip(d.line[:-1], d.line[1:])])
    assert world.free[(fine[:, 1] / RES).astype(int), (fine[:, 0] / RES).astype(int)].all()
    # And it is not the planned line: keyframes stray from it, by up to tens of centimetres.
    planned = plan_route(world, oracle, RouteSpec(spec.waypoints, spacing=0.05)).xy
    off = np.min(np.linalg.norm(route.xy[:, None] - planned[None], axis=2), axis=1)
    assert np.mean(off) > 0.08 and off.max() > 0.3
    assert route.regions[0] == "room-0" and route.regions[-1] == "room-5"


def _corridor(length: float = 2000.0, width: float = 6.0) -> tuple[np.ndarray, np.ndarray]:
    """A long straight corridor's walkable grid and its centreline (0.1 m cells)."""
    free = np.zeros((int(width / RES), int(length / RES)), bool)
    free[2:-2, 2:-2] = True
    return free, np.array([[1.0, width / 2], [length - 1.0, width / 2]])


def test_the_lateral_offset_has_the_sigma_and_correlation_length_asked_on_a_long_corridor():
    free, path = _corridor()
    sigma, length = 0.3, 4.0
    step = 0.05
    lags = np.arange(0, int(2 * length / step) + 1)
    sds, acfs = [], []
    for seed in range(3):
        d = drive(path, free, TestMotion(lateral_sigma=sigma, lateral_length=length), (seed,))
        u = d.line[200:-200, 1] - 3.0  # offsets from the centreline, 10 m from either end left out
        assert np.all(np.abs(np.diff(d.line[200:-200, 0]) - step) < 1e-3)  # straight: a sample every 0.05 m
        sds.append(u.std())
        u = u - u.mean()
        acfs.append([np.mean(u[: len(u) - k] * u[k:]) / u.var() for k in lags])
    # Sampling error of a standard deviation over 3 × 1980 m of a process of this correlation length:
    # var(s²)/σ⁴ ≈ 2 ∫ρ²/L = 2 ℓ√π / L.
    rel = math.sqrt(2 * length * math.sqrt(math.pi) / (3 * 1980.0)) / 2
    assert abs(np.mean(sds) / sigma - 1) < 3 * rel, (np.mean(sds), rel)
    acf = np.mean(acfs, axis=0)
    grid = np.linspace(0.5 * length, 1.5 * length, 201)
    fit = grid[np.argmin([np.sum((acf - np.exp(-0.5 * (lags * step / g) ** 2)) ** 2) for g in grid])]
    assert abs(fit / length - 1) < 0.1, fit
    assert abs(acf[int(length / step)] - math.exp(-0.5)) < 0.08  # exp(−½) one correlation length apart


def test_clipped_where_the_floor_is_narrower():
    free, path = _corridor(200.0, 1.4)  # 1.0 m of walkable floor: ±0.5 m either side of the centreline
    motion = TestMotion(lateral_sigma=1.0, lateral_length=4.0, clearance=0.15)
    d = drive(path, free, motion, (4,))
    u = d.line[:, 1] - 0.7
    # Walkable rows 2–11 (y 0.2–1.2 m); a row keeps 0.15 m to the floor's edge from its own and its
    # neighbours' centres in rows 4–9 only (y 0.4–1.0 m): |u| ≤ 0.3 m.
    assert np.all(np.abs(u) <= 0.3 + 1e-9) and np.max(np.abs(u)) > 0.2  # pressed against the bound, never past


def test_spacing_stays_in_its_range_and_s_is_the_driven_length(tiny):
    world, oracle = tiny
    motion = TestMotion(spacing=(0.3, 1.2), rate=1.0, speed_time=8.0)
    route = drive_route(world, oracle, RouteSpec(TOUR, seed=5), motion)
    ds = np.diff(route.s)
    assert route.s[0] == 0 and np.all(ds >= 0.3 - 1e-9) and np.all(ds <= 1.2 + 1e-9)
    np.testing.assert_allclose(route.t, np.arange(len(route.s)) / motion.rate)  # keyframes at a fixed rate
    chords = np.hypot(*np.diff(route.xy, axis=0).T)
    assert np.all(chords <= ds + 1e-9)  # s follows the path, never shorter than the straight line between keyframes
    # s is the length of the driven line up to each keyframe, measured afresh along the line.
    d = drive(planned_path(world, oracle, RouteSpec(TOUR, seed=5)), world.free, motion, (5, 1))
    run = np.r_[0.0, np.cumsum(np.hypot(*np.diff(d.line, axis=0).T))]
    for xy, s in zip(d.xy, d.s):
        near = np.flatnonzero(np.hypot(*(d.line - xy).T) < 0.05)
        assert np.min(np.abs(run[near] - s)) < 0.05
    # On a long drive the speed sweeps its range, smoothly.
    free, path = _corridor(600.0)
    d = drive(path, free, motion, (6,))
    ds = np.diff(d.s)
    assert ds.min() < 0.4 and ds.max() > 1.1
    assert np.corrcoef(ds[:-1], ds[1:])[0, 1] > 0.9  # from one second to the next the speed hardly changes
    assert d.s[-1] == pytest.approx(np.sum(np.hypot(*np.diff(d.line, axis=0).T)), abs=1.2)


def test_look_around_stays_within_its_amplitude_and_turns_slowly():
    free, path = _corridor(600.0)
    motion = TestMotion(look_amplitude=25.0, look_time=5.0)
    d = drive(path, free, motion, (7,), heading_jitter_deg=0.0)
    look = np.degrees(np.angle(np.exp(1j * (d.yaw - d.travel))))
    assert np.all(np.abs(look) < 25.0) and np.abs(look).max() > 15.0
    assert np.corrcoef(look[:-1], look[1:])[0, 1] > 0.9
    # Against the direction of motion between keyframes (a straight corridor: the offset turns it by a few degrees).
    motion_dir = np.degrees(np.arctan2(*np.diff(d.xy, axis=0).T[::-1]))
    assert np.all(np.abs(np.degrees(d.yaw[:-1]) - motion_dir) < 25.0 + 15.0)
    still = drive(path, free, TestMotion(look_amplitude=0.0), (7,), heading_jitter_deg=0.0)
    assert np.allclose(still.yaw, still.travel)


def test_same_seed_same_drive_another_seed_another(tiny):
    world, oracle = tiny
    spec = RouteSpec(TOUR[:5], seed=3)
    a, b = (drive_route(world, oracle, spec, TestMotion()) for _ in range(2))
    c = drive_route(world, oracle, RouteSpec(spec.waypoints, seed=4), TestMotion())
    assert all(np.array_equal(x, y) for x, y in ((a.xy, b.xy), (a.yaw, b.yaw), (a.s, b.s), (a.t, b.t)))
    n = min(len(a.xy), len(c.xy))
    assert not np.allclose(a.xy[:n], c.xy[:n]) and not np.allclose(a.yaw[:n], c.yaw[:n])
    planned = plan_route(world, oracle, spec)  # the mapping tour is untouched by it
    assert planned.t is None and planned.height is None and planned.pitch == 0 and planned.trace is None


def test_the_camera_of_the_test_platform():
    free, path = _corridor(50.0)
    d = drive(path, free, TestMotion(camera_height=0.45, pitch=-10.0), (1,))
    assert d.height == 0.45 and d.pitch == pytest.approx(math.radians(-10.0))
    assert drive(path, free, TestMotion(), (1,)).height is None


def test_a_driven_tour_of_a_furnished_flat_never_cuts_through_furniture_or_walls(tmp_path):
    # The full benchmark's first test tour of the shipped apartment, as generation drives it: where the
    # planned line runs close to furniture the clear run beside it switches sides, and the driven line
    # jumped across it (chords up to 1.25 m long through a door jamb and furniture: keyframes inside
    # them, issue 27). Every chord of the driven line, sampled finely, stays within the tolerance of the
    # walkable floor — brute force: each sample off the floor against every walkable cell.
    from topobench_sim.generate.pipeline import _round_plans
    from topobench_sim.generate.recipe import load_generator
    from topobench_sim.generate.units import variant_recipe
    from topobench_sim.routes.motion import MAX_CHORD, MOTION_SEED_TAG, OFF_FLOOR_TOL

    recipe = load_generator("topobench-sim")
    scenes = [(str(p), load_recipe(p)) for p in recipe.scenes if p.stem == "apartment"]
    _, units, _ = _round_plans(recipe, scenes, 0, "as-is", tmp_path, 1)
    unit = units[1]  # world 0's test tour
    world = build_world(variant_recipe(load_recipe(Path(unit.scene)), unit.world_seed, unit.fidelity_mode))
    oracle = GeodesicOracle(world.free)
    spec = RouteSpec(unit.waypoints, unit.spacing, seed=unit.route_seed)
    d = drive(planned_path(world, oracle, spec), world.free, unit.motion, (spec.seed, MOTION_SEED_TAG))

    def depth_of_chords(line):  # per chord, how far its finest samples go off the floor (brute force)
        walkable = np.argwhere(world.free)
        out = []
        for a, b in zip(line[:-1], line[1:]):
            fine = a + np.linspace(0, 1, 41)[:, None] * (b - a)
            rc = np.unique(np.stack([(fine[:, 1] / RES).astype(int), (fine[:, 0] / RES).astype(int)], axis=1), axis=0)
            off = rc[~world.free[rc[:, 0], rc[:, 1]]]
            out.append(max((float(np.min(np.hypot(*(walkable - x).T))) * RES for x in off), default=0.0))
        return np.array(out)

    driven = depth_of_chords(d.line)
    assert driven.max() <= OFF_FLOOR_TOL + 1e-9, driven.max()
    assert np.max(np.hypot(*np.diff(d.line, axis=0).T)) <= MAX_CHORD + 1e-9  # and no sideways dash
