"""Smooth routes through free space: shortest paths between waypoints, shortcut and resampled
at a fixed travelled-distance spacing, heading along the path with seeded jitter."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np
from scipy.ndimage import gaussian_filter1d

from topobench_sim.errors import InputError
from topobench_sim.records import OdometryNoise
from topobench_sim.world.geodesic import GeodesicOracle


@dataclass(frozen=True)
class RouteSpec:
    """Where to go: region ids or explicit 'x,y' points, visited in order."""

    waypoints: tuple[str, ...]
    spacing: float = 0.5
    heading_jitter_deg: float = 4.0
    seed: int = 0


@dataclass(frozen=True)
class Route:
    """Keyframe poses: xy (n, 2), yaw (n,), travelled distance s (n,), and the region of each keyframe.
    A driven tour (routes/motion.py) also has its timestamps `t` (None: s over the mapping robot's
    speed), its camera's height (None: the scene camera's) and pitch (rad, positive up), and `trace`,
    its line between keyframes (None: the keyframes themselves), which conditions keep clear."""

    xy: np.ndarray
    yaw: np.ndarray
    s: np.ndarray
    regions: tuple[str, ...]
    t: np.ndarray | None = None
    height: float | None = None
    pitch: float = 0.0
    trace: np.ndarray | None = None


def _waypoint(world, token: str) -> np.ndarray:
    try:
        return np.array(world.plan.region(token).center)
    except KeyError:
        pass
    try:
        x, y = (float(v) for v in token.split(","))
        return np.array([x, y])
    except ValueError:
        raise InputError(token, "not a region id or an 'x,y' point",
                         f"regions are {', '.join(r.id for r in world.plan.regions)}") from None


def _shortcut(oracle: GeodesicOracle, pts: np.ndarray) -> np.ndarray:
    """Drop path points while the straight line to a later one stays free (string pulling)."""
    out = [pts[0]]
    i = 0
    while i < len(pts) - 1:
        j = len(pts) - 1
        while j > i + 1 and not oracle.segment_free(pts[i], pts[j]):
            j = (i + j) // 2 if j - i > 8 else j - 1
        out.append(pts[j])
        i = j
    return np.array(out)


def _resample(pts: np.ndarray, spacing: float) -> tuple[np.ndarray, np.ndarray]:
    seg = np.hypot(*np.diff(pts, axis=0).T)
    s = np.r_[0.0, np.cumsum(seg)]
    n = max(2, int(math.floor(s[-1] / spacing)) + 1)
    t = np.arange(n) * spacing
    return np.stack([np.interp(t, s, pts[:, 0]), np.interp(t, s, pts[:, 1])], axis=1), t


def planned_path(world, oracle: GeodesicOracle, spec: RouteSpec) -> np.ndarray:
    """The planned line through the spec's waypoints, (k, 2): shortest paths, string-pulled, corners
    rounded. The mapping tour is keyframed along it (`plan_route`); a test tour is driven beside it."""
    if len(spec.waypoints) < 2:
        raise InputError(",".join(spec.waypoints), "a route needs at least two waypoints")
    pts = [_waypoint(world, w) for w in spec.waypoints]
    legs = []
    for a, b in zip(pts[:-1], pts[1:]):
        leg = oracle.path(a, b)
        if len(leg) == 0:
            raise InputError(f"{a.tolist()}→{b.tolist()}", "no free path between these waypoints",
                             "pick waypoints in connected regions")
        legs.append(_shortcut(oracle, leg))
    path = np.concatenate([legs[0]] + [leg[1:] for leg in legs[1:]])
    # Round corners a little so the heading turns smoothly (Chaikin, two passes), keeping the ends.
    for _ in range(2):
        q = 0.75 * path[:-1] + 0.25 * path[1:]
        r = 0.25 * path[:-1] + 0.75 * path[1:]
        path = np.concatenate([path[:1], np.stack([q, r], axis=1).reshape(-1, 2), path[-1:]])
    return path


def regions_of(world, xy: np.ndarray) -> tuple[str, ...]:
    """The region id of each point ('' outside every region)."""
    return tuple((world.region_at(x, y).id if world.region_at(x, y) else "") for x, y in xy)


def plan_route(world, oracle: GeodesicOracle, spec: RouteSpec) -> Route:
    """Plan a route through the spec's waypoints; keyframes every `spacing` metres of travel."""
    xy, s = _resample(planned_path(world, oracle, spec), spec.spacing)
    d = np.gradient(xy, axis=0)
    yaw = np.unwrap(np.arctan2(d[:, 1], d[:, 0]))
    yaw = gaussian_filter1d(yaw, 1.0, mode="nearest")
    rng = np.random.default_rng(spec.seed)
    jitter = gaussian_filter1d(rng.normal(0, math.radians(spec.heading_jitter_deg), len(yaw)), 1.5, mode="nearest")
    yaw = np.arctan2(np.sin(yaw + jitter), np.cos(yaw + jitter))
    return Route(xy, yaw, s, regions_of(world, xy))


def relative_step(p_xy, p_yaw: float, c_xy, c_yaw: float) -> tuple[float, float, float]:
    """Motion (dx, dy, dyaw) from pose p to pose c, expressed in p's robot frame."""
    c, s = math.cos(p_yaw), math.sin(p_yaw)
    gx, gy = c_xy[0] - p_xy[0], c_xy[1] - p_xy[1]
    return c * gx + s * gy, -s * gx + c * gy, math.atan2(math.sin(c_yaw - p_yaw), math.cos(c_yaw - p_yaw))


@dataclass(frozen=True)
class OdometryBias:
    """One traversal's systematic odometry errors: distances read (1 + scale)× the true ones, turns
    (1 + turn_scale)×, and the heading gains yaw_per_m rad per metre travelled."""

    scale: float = 0.0
    turn_scale: float = 0.0
    yaw_per_m: float = 0.0


_DRIFT_TAG = 0x64726966  # keeps a traversal's drift draw apart from its steps' draws (4-word seeds)


def _seed_words(seed: Sequence[int]) -> list[int]:
    return [int(v) & 0xFFFFFFFF for v in seed]


def traversal_bias(noise: OdometryNoise, seed: Sequence[int]) -> OdometryBias:
    """The drift of one traversal under the split's model, drawn once from `seed` (the split's seed and
    the traversal's), Gaussian with the model's σ for each of the three systematic errors."""
    words = _seed_words(seed)
    z = np.random.default_rng(words + [0] * max(0, 4 - len(words)) + [_DRIFT_TAG]).standard_normal(3)
    return OdometryBias(noise.scale * float(z[0]), noise.turn_scale * float(z[1]), noise.yaw_per_m * float(z[2]))


def noisy_step(p_xy, p_yaw: float, c_xy, c_yaw: float, noise: OdometryNoise, seed: Sequence[int],
               bias: OdometryBias = OdometryBias()) -> tuple[float, float, float]:
    """The odometry of one step: the true motion from pose p to pose c (p's robot frame) under the
    traversal's drift `bias`, plus Gaussian noise of the split's model drawn from `seed` (so the same
    step is the same reading in every case). Without a bias the reading is the white-noise one alone."""
    dx, dy, dyaw = relative_step(p_xy, p_yaw, c_xy, c_yaw)
    z = np.random.default_rng(_seed_words(seed)).standard_normal(3)
    dist = math.hypot(dx, dy)
    st = noise.trans * dist + noise.trans_floor
    sr = noise.rot * abs(dyaw) + noise.rot_floor
    k = 1.0 + bias.scale
    return (k * dx + st * float(z[0]), k * dy + st * float(z[1]),
            (1.0 + bias.turn_scale) * dyaw + bias.yaw_per_m * dist + sr * float(z[2]))


def nearest_first(world, regions: Sequence[str], start: str) -> list[str]:
    """Regions of one floor in nearest-neighbour order from `start` (route distances on its floor, ties
    to the earlier region; one unreachable from the last ends the order): how tours visit regions."""
    regions = list(regions)
    centres = np.array([world.plan.region(r).center for r in regions])
    dist = GeodesicOracle(world.free).distances(centres)
    order = [regions.index(start)]
    left = set(range(len(regions))) - set(order)
    while left:
        nxt = min(left, key=lambda j: (dist[order[-1], j], j))
        if not math.isfinite(dist[order[-1], nxt]):
            break
        order.append(nxt)
        left.remove(nxt)
    return [regions[i] for i in order]
