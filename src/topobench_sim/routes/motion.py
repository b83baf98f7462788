"""A second robot's drive along a planned route (the test tour): a smooth lateral offset from the
planned line kept on walkable floor with clearance, a smooth speed profile with keyframes at a fixed
rate, slow look-around of the camera, and the test platform's camera height and pitch.

The mapping tour follows the planned line itself (routes/plan.py); a test tour driven by `drive`
revisits its places from beside the line, at other spacings, looking elsewhere — as a real robot's
revisit does (docs/generation.md, "Test tours driven as a second robot would", says where each
default comes from)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np
from scipy.ndimage import distance_transform_edt, gaussian_filter1d, grey_erosion
from scipy.special import ndtr

import topobench_sim.exact as exact
from topobench_sim.routes.plan import Route, RouteSpec, planned_path, regions_of
from topobench_sim.world.layouts import RES

STEP = RES / 2        # metres between the samples of the driven line (and between scanned offsets)
BEND_SMOOTH = 0.3     # metres: the Gaussian that rounds the planned line's corners before it is offset
SMOOTH = 0.25         # metres: the Gaussian of each smoothing pass of the clipped offset
PASSES = 8            # smoothings (each followed by a clip) that ease the line in and out of narrow floor
MAX_BEND = 0.5        # an offset inside a bend stays within half its radius: the driven line never loops
REPAIR_M = 0.5        # metres of line each side of a chord off the floor kept nearest the planned line (doubling)
REPAIR_ROUNDS = 6
MAX_CHORD = 3 * STEP  # metres between consecutive samples of the driven line (MAX_SWING's bound in a tight turn)
OFF_FLOOR_TOL = RES   # metres a driven chord may go off the walkable floor (into the robot radius it keeps): ≤ 0.1 of 0.25
MAX_SWING = 2.0       # outside it, within two: samples of the driven line stay 3 STEP apart at most (a tight turn is turned in place)
TRACE_EVERY = 5       # line samples between two points of a driven route's trace (0.25 m)
_TAGS = {"lateral": 0x6C6174, "speed": 0x737064, "look": 0x6C6F6F, "jitter": 0x6A6974}


@dataclass(frozen=True)
class TestMotion:
    """How the test robot drives (every length in metres, time in seconds, angle in degrees).

    lateral_sigma, lateral_length: the lateral offset from the planned line, a stationary Gaussian
    process over travelled distance with standard deviation `lateral_sigma` and squared-exponential
    correlation length `lateral_length` (correlation exp(−d²/2ℓ²) at d metres apart); shrunk where
    the floor is narrower, so that every point of the driven line keeps `clearance` metres of
    walkable floor (which already leaves the robot's radius to walls and furniture) to its side.
    spacing, rate: keyframes `rate` times a second; the speed varies smoothly (correlation time
    `speed_time`) so that consecutive keyframes lie spacing[0]…spacing[1] metres apart along the path
    (uniform over the range), at speeds spacing × rate. look_amplitude, look_time: the camera's
    heading turns away from the direction of travel by amplitude · tanh(g(t)), g a unit Gaussian
    process with correlation time `look_time`: smooth, never beyond ±amplitude. camera_height (None:
    the scene camera's) and pitch (positive up) of the test platform's camera."""

    __test__ = False  # not a pytest class, for all its name

    lateral_sigma: float = 0.3
    lateral_length: float = 4.0
    clearance: float = 0.1
    spacing: tuple[float, float] = (0.3, 1.2)
    rate: float = 1.0
    speed_time: float = 8.0
    look_amplitude: float = 25.0
    look_time: float = 5.0
    camera_height: float | None = None
    pitch: float = 0.0

    def to_json(self) -> dict:
        """As split.json records it (the recipe's block, resolved)."""
        return {"lateral_sigma": self.lateral_sigma, "lateral_length": self.lateral_length,
                "clearance": self.clearance, "spacing": list(self.spacing), "rate": self.rate,
                "speed_time": self.speed_time, "look_amplitude": self.look_amplitude, "look_time": self.look_time,
                "camera_height": self.camera_height, "pitch": self.pitch}


def platform_cameras(motion: TestMotion | dict | None) -> tuple[float, ...]:
    """The test platform's camera mounting height (m) where a motion (or split.json's record of one) sets
    its own, else none: what a building's route oracle must know to tell its storeys apart."""
    if motion is None:
        return ()
    height = motion.get("camera_height") if isinstance(motion, dict) else motion.camera_height
    return () if height is None else (float(height),)


@dataclass(frozen=True)
class Drive:
    """A driven tour: keyframe positions xy (n, 2), camera yaw (n,), travelled distance s (n,) along the
    driven line, timestamps t (n,), the heading of travel at each keyframe (n,), the camera's height
    (None: the scene camera's) and pitch (rad), and the driven line itself (m, 2) every STEP metres."""

    xy: np.ndarray
    yaw: np.ndarray
    s: np.ndarray
    t: np.ndarray
    travel: np.ndarray
    height: float | None
    pitch: float
    line: np.ndarray


def _half(width: float) -> int:
    return int(math.ceil(4 * width))


def _kernel(width: float) -> np.ndarray:
    """A Gaussian of σ = `width` samples out to 4σ, of unit L2 norm (white noise through it keeps unit variance)."""
    half = _half(width)
    kernel = np.exp(-0.5 * (np.arange(-half, half + 1) / max(width, 1e-12)) ** 2)
    return kernel / math.sqrt(float(np.sum(kernel ** 2)))


def smooth_noise(rng: np.random.Generator, n: int, step: float, length: float) -> np.ndarray:
    """n samples, `step` apart, of a stationary unit-variance Gaussian process with squared-exponential
    correlation exp(−d²/2ℓ²), ℓ = `length` (in the unit of `step`): white noise convolved with a
    Gaussian of σ = ℓ/√2, with enough noise on either side that the ends are as random as the middle."""
    return _filtered_noise(rng, n, length / math.sqrt(2) / step)


def _filtered_noise(rng: np.random.Generator, n: int, width: float) -> np.ndarray:
    """n samples of white noise through `_kernel(width)`, drawn with margin enough for a full window at each end."""
    return exact.convolve(rng.standard_normal(n + 2 * _half(width)), _kernel(width), mode="valid")


def clearance_map(free: np.ndarray) -> np.ndarray:
    """Metres from each cell's centre to the edge of the walkable floor: the distance transform of
    `free` less half a cell (RES/2 at the floor's last cells, −RES/2 off it). The floor already
    leaves the robot's radius (world/record.py ROBOT_RADIUS) to walls and furniture."""
    return distance_transform_edt(free) * RES - RES / 2


def safe_clearance(clear: np.ndarray) -> np.ndarray:
    """The least clearance of each cell and its eight neighbours (off the grid: −1): a point whose
    cell keeps a margin here keeps it anywhere within one cell of it, so a line sampled every STEP
    and its keyframes in between keep it too."""
    return grey_erosion(clear, size=(3, 3), mode="constant", cval=-1.0)


def _cells(free: np.ndarray, pts: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Row and column of each point's cell, and whether it lies inside the grid."""
    col = np.floor(pts[..., 0] / RES).astype(int)
    row = np.floor(pts[..., 1] / RES).astype(int)
    inside = (row >= 0) & (row < free.shape[0]) & (col >= 0) & (col < free.shape[1])
    return np.clip(row, 0, free.shape[0] - 1), np.clip(col, 0, free.shape[1] - 1), inside


def point_clearance(free: np.ndarray, clear: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """The clearance (clearance_map) of each point's cell; −1 off the grid or off the walkable floor."""
    row, col, inside = _cells(free, pts)
    return np.where(inside & free[row, col], clear[row, col], -1.0)


def held_points(held: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """Whether each point lies in a `held` cell (a boolean grid of the walkable grid's shape)."""
    row, col, inside = _cells(held, pts)
    return inside & np.asarray(held, bool)[row, col]


def _dense(path: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The planned polyline every STEP metres of its length (on the walkable floor, as the mapping tour
    walks it), and the heading of travel along it with its corners rounded by a Gaussian of BEND_SMOOTH
    metres, so that the offsets' normals turn smoothly. (Points of the rounded line itself would cut
    corners off the floor.)"""
    seg = np.hypot(*np.diff(path, axis=0).T)
    keep = np.r_[True, seg > 1e-9]
    path = path[keep]
    s = np.r_[0.0, np.cumsum(seg[keep[1:]])]
    n = max(2, int(math.floor(s[-1] / STEP)) + 1)
    t = np.linspace(0.0, s[-1], n)
    pts = np.stack([np.interp(t, s, path[:, 0]), np.interp(t, s, path[:, 1])], axis=1)
    d = np.gradient(gaussian_filter1d(pts, BEND_SMOOTH / STEP, axis=0, mode="nearest"), axis=0)
    return pts, np.unwrap(np.arctan2(d[:, 1], d[:, 0]))


def _room(free: np.ndarray, clear: np.ndarray, pts: np.ndarray, normal: np.ndarray, reach: float,
          margin: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For each point, the offsets along its normal that keep `margin` of clearance: the ends (lo, hi)
    of the clear run of scanned offsets that holds 0 (or the one nearest 0 where the line itself is
    not clear), and whether any scanned offset is clear. Where none is, lo = hi = the offset of most
    clearance."""
    k = int(math.ceil(reach / STEP))
    offs = np.arange(-k, k + 1) * STEP
    c = point_clearance(free, clear, pts[:, None, :] + offs[None, :, None] * normal[:, None, :])
    ok = c >= margin
    idx = np.arange(len(offs))
    any_ok = ok.any(axis=1)
    dist = np.where(ok, np.abs(idx - k) + 0.25 * (idx < k), np.inf)  # nearest 0, the left side on a tie
    centre = np.where(any_ok, np.argmin(dist, axis=1), np.argmax(c, axis=1))
    below = np.where(~ok & (idx < centre[:, None]), idx, -1).max(axis=1) + 1
    above = np.where(~ok & (idx > centre[:, None]), idx, len(offs)).min(axis=1) - 1
    lo = np.where(any_ok, below, centre)
    hi = np.where(any_ok, above, centre)
    return offs[lo], offs[hi], any_ok


def _smoothing(sigma: float, length: float) -> tuple[float, float]:
    """The Gaussian (m) of each of the PASSES smoothings of the offset, and that of the process drawn
    before them, such that both together have the asked correlation length: Gaussians compose by
    adding variances, and the process is white noise smoothed by a Gaussian of σ = ℓ/√2."""
    total = length / math.sqrt(2)
    each = min(SMOOTH, 0.5 * total / math.sqrt(PASSES))
    return each, math.sqrt(total ** 2 - PASSES * each ** 2)


def _smooth(u: np.ndarray, each: float) -> np.ndarray:
    return gaussian_filter1d(u, each / STEP, mode="nearest") if each > 0 else u


def lateral_offsets(free: np.ndarray, pts: np.ndarray, heading: np.ndarray, params: TestMotion,
                    rng: np.random.Generator, held: np.ndarray | None = None) -> np.ndarray:
    """The driven line's offsets (metres, positive to the left) from the planned points `pts` (STEP
    apart, heading of travel `heading`), each inside the clear run of offsets beside its point and, in
    a bend, within MAX_BEND of its radius on the inside; 0 at points whose cell is `held` (a grid like
    `free`: where the robot keeps to the planned line, such as a lift car). The Gaussian process of the
    params is clipped to these bounds and then smoothed and clipped again PASSES times, so the line
    eases in and out where the floor narrows (and into a held place); on open floor the smoothings are
    part of the process (its correlation length is the one asked), and the last clip keeps every point
    clear."""
    clear = safe_clearance(clearance_map(free))
    normal = np.stack([-np.sin(heading), np.cos(heading)], axis=1)
    each, first = _smoothing(params.lateral_sigma, params.lateral_length)
    impulse = np.zeros(2 * int(math.ceil(8 * params.lateral_length / STEP)) + 1)
    impulse[len(impulse) // 2] = 1.0
    for _ in range(PASSES):
        impulse = _smooth(impulse, each)
    gain = exact.norm(exact.convolve(impulse, _kernel(first / STEP)))
    u = params.lateral_sigma / gain * _filtered_noise(rng, len(pts), first / STEP)
    reach = max(float(np.max(np.abs(u), initial=0.0)), STEP)
    lo, hi, _ = _room(free, clear, pts, normal, reach, params.clearance)
    turn = np.diff(heading)
    turn = np.where(np.abs(np.r_[turn[:1], turn]) > np.abs(np.r_[turn, turn[-1:]]), np.r_[turn[:1], turn],
                    np.r_[turn, turn[-1:]])  # the larger turn of the steps on either side, signed
    radius = STEP / np.maximum(np.abs(turn), 1e-12)
    left = np.where(turn > 0, MAX_BEND, MAX_SWING) * radius   # a left bend's inside is to the left
    right = np.where(turn < 0, MAX_BEND, MAX_SWING) * radius
    hi = np.maximum(np.minimum(hi, left), lo)   # where the bend bound and the floor disagree, the floor wins
    lo = np.minimum(np.maximum(lo, -right), hi)
    if held is not None:
        pinned = held_points(held, pts)
        lo, hi = np.where(pinned, 0.0, lo), np.where(pinned, 0.0, hi)
    return _kept_on_the_floor(free, clear, pts, normal, reach, u, lo, hi, each)


def _kept_on_the_floor(free: np.ndarray, clear: np.ndarray, pts: np.ndarray, normal: np.ndarray, reach: float,
                       drawn: np.ndarray, lo: np.ndarray, hi: np.ndarray, each: float) -> np.ndarray:
    """The drawn offsets clipped to [lo, hi] and smoothed PASSES times — then kept on the floor.
    Every point keeps its clearance, but where the clear run beside the line moves (where the planned
    line passes close to furniture, the run nearest it can switch sides) consecutive points can lie far
    apart (more than MAX_CHORD) and the chord between them cross furniture or a wall. There the robot
    keeps to the planned line (the mapping tour's: on the walkable floor, or as near it as the
    planner's rounded corners are) over a stretch that doubles until no chord leaves the floor where
    the planned line's does not, easing off it inside the floor's own run there (margin 0)."""

    def settle(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        u = np.clip(drawn, lo, hi)
        for _ in range(PASSES):
            u = np.clip(_smooth(u, each), lo, hi)
        return u

    u = settle(lo, hi)
    width = REPAIR_M
    lo0, hi0, _ = _room(free, clear, pts, normal, reach, 0.0)
    depth = off_floor_depth(free)
    planned_off = chords_off_floor(free, pts, depth)  # where the planned line itself cuts a corner of the floor
    for _ in range(REPAIR_ROUNDS):
        line = pts + u[:, None] * normal
        jump = np.hypot(*np.diff(line, axis=0).T) > MAX_CHORD  # a sideways dash, not a drive
        bad = np.flatnonzero((chords_off_floor(free, line, depth) & ~planned_off) | jump)
        if not len(bad):
            break
        near = np.zeros(len(pts), bool)
        w = int(math.ceil(width / STEP))
        for i in bad:
            near[max(0, i - 2 * w):i + 2 + 2 * w] = True
        pin = np.zeros(len(pts), bool)
        for i in bad:
            pin[max(0, i - w):i + 2 + w] = True
        lo, hi = np.where(near, np.minimum(lo0, 0.0), lo), np.where(near, np.maximum(hi0, 0.0), hi)
        lo, hi = np.where(pin, 0.0, lo), np.where(pin, 0.0, hi)
        u = settle(lo, hi)
        width *= 2
    return u

def chords_off_floor(free: np.ndarray, line: np.ndarray, depth: np.ndarray | None = None) -> np.ndarray:
    """Whether the straight chord from each point of a polyline to the next (sampled every STEP/4) goes
    more than OFF_FLOOR_TOL off the walkable floor `free`: the robot's body would run into furniture or
    a wall (the floor already keeps its radius from them; the planned line's rounded corners stay within
    the tolerance). `depth`: `off_floor_depth(free)`, when the caller has it."""
    depth = off_floor_depth(free) if depth is None else depth
    seg = line[1:] - line[:-1]
    n = max(2, int(math.ceil(float(np.max(np.hypot(*seg.T), initial=0.0)) / (STEP / 4))) + 1)
    t = np.linspace(0.0, 1.0, n)
    samples = line[:-1, None, :] + t[None, :, None] * seg[:, None, :]
    row, col, inside = _cells(free, samples)
    return ~(inside & (depth[row, col] <= OFF_FLOOR_TOL)).all(axis=1)


def off_floor_depth(free: np.ndarray) -> np.ndarray:
    """Metres from each cell to the walkable floor (0 on it)."""
    return distance_transform_edt(~np.asarray(free, bool)) * RES


def _unit_noise(seed: Sequence[int], tag: str) -> np.random.Generator:
    return np.random.default_rng([int(v) & 0xFFFFFFFF for v in seed] + [_TAGS[tag]])


def _held_ends(path: np.ndarray, pts: np.ndarray, line: np.ndarray, held: np.ndarray | None) -> tuple[np.ndarray, bool]:
    """The driven line begun and ended exactly at the planned path's ends where these lie in `held`
    cells (the robot stands there: the rounding of the line's corners would stop it short), and
    whether its end is such a place (then a keyframe must lie on it)."""
    if held is None:
        return line, False
    start, end = held_points(held, path[[0, -1]])
    if start and np.hypot(*(line[0] - path[0])) > 1e-9:
        line = np.vstack([path[:1], line])
    if end and np.hypot(*(line[-1] - path[-1])) > 1e-9:
        line = np.vstack([line, path[-1:]])
    return line, bool(end)


def drive(path: np.ndarray, free: np.ndarray, params: TestMotion, seed: Sequence[int],
          heading_jitter_deg: float = 4.0, held: np.ndarray | None = None) -> Drive:
    """The test robot's keyframes along a planned polyline `path` (k, 2) through the walkable grid
    `free`: offset, speed, look-around and camera of `params`, every draw from `seed` (the same seed
    gives the same bytes). Travelled distance s is measured along the driven line; timestamps are the
    keyframe index over the rate; the camera's yaw is the heading of travel plus the look-around plus
    the route's small heading jitter (as on the map, routes/plan.py). `held` (a boolean grid like
    `free`, None: nowhere) marks where the robot keeps to the planned line — no lateral offset — and
    stands: a path that begins or ends in a held cell (a lift car) is driven from or to its exact end,
    the last keyframe there (after a shorter last step: the robot stops)."""
    path = np.asarray(path, float)
    pts, heading = _dense(path)
    u = lateral_offsets(free, pts, heading, params, _unit_noise(seed, "lateral"), held)
    line = pts + u[:, None] * np.stack([-np.sin(heading), np.cos(heading)], axis=1)
    line, stop = _held_ends(path, pts, line, held)
    run = np.r_[0.0, np.cumsum(np.hypot(*np.diff(line, axis=0).T))]
    lo, hi = params.spacing
    n_max = int(math.ceil(run[-1] / lo)) + 2
    share = ndtr(smooth_noise(_unit_noise(seed, "speed"), n_max, 1.0, params.speed_time * params.rate))
    s = np.r_[0.0, np.cumsum(lo + (hi - lo) * share)]
    s = s[s <= run[-1] + 1e-9]
    if stop and run[-1] - s[-1] > 1e-9:
        s = np.r_[s, run[-1]]
    if len(s) < 2:
        s = np.array([0.0, run[-1]])
    xy = np.stack([np.interp(s, run, line[:, 0]), np.interp(s, run, line[:, 1])], axis=1)
    d = np.gradient(line, axis=0)
    travel_line = gaussian_filter1d(np.unwrap(np.arctan2(d[:, 1], d[:, 0])), 0.25 / STEP, mode="nearest")
    travel = np.interp(s, run, travel_line)
    t = np.arange(len(s)) / params.rate
    look = math.radians(params.look_amplitude) * np.tanh(
        smooth_noise(_unit_noise(seed, "look"), len(s), 1.0 / params.rate, params.look_time))
    jitter = gaussian_filter1d(_unit_noise(seed, "jitter").normal(0, math.radians(heading_jitter_deg), len(s)), 1.5,
                               mode="nearest")
    yaw = travel + look + jitter
    return Drive(xy, np.arctan2(np.sin(yaw), np.cos(yaw)), s, t, np.arctan2(np.sin(travel), np.cos(travel)),
                 params.camera_height, math.radians(params.pitch), line)


MOTION_SEED_TAG = 0x6D6F74  # keeps a driven tour's draws apart from the planned route's jitter


def drive_route(world, oracle, spec: RouteSpec, params: TestMotion) -> Route:
    """The route a second robot drives through the spec's waypoints: the planned line (routes/plan.py)
    driven by `drive` on the world's walkable grid, seeded from the spec's seed; its trace every 0.25 m
    (conditions keep their clutter and people off it, as off a mapping route's keyframes)."""
    d = drive(planned_path(world, oracle, spec), world.free, params, (spec.seed, MOTION_SEED_TAG),
              spec.heading_jitter_deg)
    trace = np.concatenate([d.line[::TRACE_EVERY], d.line[-1:]])
    return Route(d.xy, d.yaw, d.s, regions_of(world, d.xy), t=d.t, height=d.height, pitch=d.pitch, trace=trace)
