"""The window kernel (DESIGN §3): is a candidate test sequence a revisit, novel, or neither, and of
which type? One pure function, used by generation, mining, re-derivation and `topobench verify` alike.

Inputs are poses and similarities, never stored answers: ground truth comes from poses alone,
novelty from straight-line distances to the mapping keyframes, recognisability and the measured
ambiguity from the typing model's similarities.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from topobench_sim.ambiguity.classify import CaseMeasure, at_precision, measure_novel, measure_revisit
from topobench_sim.records import MeasureParams

REVISIT, NOVEL, NEITHER = "revisit", "novel", "neither"
# Why a window is not a case; the statistics count windows by these.
PARTIAL = "partly overlapping"
UNRECOGNISABLE = "unrecognisable revisit"
BELOW_TAU_A = "novel below τ_a"
NO_FULL_WINDOW = "no full window"
DROP_REASONS: tuple[str, ...] = (PARTIAL, UNRECOGNISABLE, BELOW_TAU_A, NO_FULL_WINDOW)


@dataclass(frozen=True)
class Poses:
    """Poses of keyframes: xy (n, 2) in metres, yaw (n,) in radians and, where known, the camera's
    height z (n,) in metres. Distances are 3D when z is given (DESIGN §3: the same x, y on another
    storey is another place); a constant z (one storey) gives exactly the planar distances."""

    xy: np.ndarray
    yaw: np.ndarray
    z: np.ndarray | None = None

    def take(self, idx) -> "Poses":
        """The poses of the given rows."""
        idx = np.asarray(idx, dtype=np.intp)
        return Poses(np.asarray(self.xy)[idx], np.asarray(self.yaw)[idx],
                     None if self.z is None else np.asarray(self.z)[idx])

    @property
    def points(self) -> np.ndarray:
        """(n, 2) x, y, or (n, 3) x, y, z where z is known: what distances are measured between."""
        xy = np.asarray(self.xy, float).reshape(-1, 2)
        return xy if self.z is None else np.column_stack([xy, np.asarray(self.z, float).reshape(-1)])

    @staticmethod
    def concat(*parts: "Poses") -> "Poses":
        """Poses of several sequences one after the other (with z where every part has it)."""
        z = None if any(p.z is None for p in parts) or not parts else \
            np.concatenate([np.asarray(p.z, float).reshape(-1) for p in parts])
        return Poses(np.concatenate([np.asarray(p.xy, float).reshape(-1, 2) for p in parts]),
                     np.concatenate([np.asarray(p.yaw, float).reshape(-1) for p in parts]), z)


def frame_poses(frames) -> Poses:
    """The poses of traversal frames (records.Frame: x, y, z, yaw), with their heights."""
    frames = list(frames)
    return Poses(np.array([[f.x, f.y] for f in frames], float).reshape(-1, 2), np.array([f.yaw for f in frames], float),
                 np.array([f.z for f in frames], float))


def pairwise_distance(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(len(a), len(b)) straight-line distances between points (rows of 2 or 3 coordinates; a point
    without z is compared in the plane)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    a, b = (a, b) if a.shape[1] == b.shape[1] else (a[:, :2], b[:, :2])
    return np.linalg.norm(a[:, None, :] - b[None, :, :], axis=2)


@dataclass(frozen=True)
class Verdict:
    """What the kernel found for one window: its kind, the ground truth per test keyframe, the
    route distance of every map index to the last keyframe's true place (revisits), the measure,
    and, when the window is not a case, why. `recognition`: the best sim of the last test keyframe
    to a member of its ground truth, the value compared with T2 (None without ground truth)."""

    kind: str
    gt: tuple[tuple[int, ...], ...]
    route_to_gt: tuple[float, ...]
    measure: CaseMeasure | None
    reason: str | None
    recognition: float | None = None

    @property
    def type(self) -> str | None:
        """The case type, or None when the window is not a case."""
        return None if self.reason is not None or self.measure is None else self.measure.type


def ground_truth(test: Poses, prior: Poses, radius: float = 1.5, heading_deg: float = 90.0) -> tuple[tuple[int, ...], ...]:
    """Per test keyframe, the map indices within `radius` metres (3D where the poses carry z) and
    `heading_deg` of heading: poses only."""
    d = pairwise_distance(test.points, prior.points)
    dh = np.abs(np.angle(np.exp(1j * (np.asarray(test.yaw, float)[:, None] - np.asarray(prior.yaw, float)[None, :]))))
    ok = (d <= radius) & (dh <= np.radians(heading_deg) + 1e-12)
    return tuple(tuple(int(j) for j in np.flatnonzero(row)) for row in ok)


def nearest_mapping_distance(test: Poses, mapping: Poses) -> np.ndarray:
    """Per test keyframe, the straight-line distance (3D where the poses carry z) to the nearest
    mapping keyframe (inf for an empty map)."""
    tp, mp = test.points, mapping.points
    if len(mp) == 0:
        return np.full(len(tp), np.inf)
    return np.min(pairwise_distance(tp, mp), axis=1)


def judge_window(sim: np.ndarray, test: Poses, prior: Poses, n_mapping: int, params: MeasureParams, *,
                 route: np.ndarray | None = None,
                 route_to_gt: np.ndarray | Callable[[tuple[int, ...]], np.ndarray] | None = None) -> Verdict:
    """Classify and type one window.

    `sim` is the L×M similarity of the test keyframes to the map indices (M = mapping keyframes,
    then intermediate keyframes of the loop variant), `prior` their poses, `n_mapping` how many of
    them are mapping keyframes. Route distances come as the M×M `route`, as a stored case's
    `route_to_gt`, or as a function giving it from the ground-truth members (a re-check that measures
    routes from the world); they are needed only for revisits.

    Novel: every test keyframe lies farther than the halo (straight line, 3D) from every mapping
    keyframe — the intermediate stretch is the robot's own path and does not count. Revisit: not
    novel, the last keyframe has ground truth, and one of its members scores ≥ T2. Anything else
    is neither (partly overlapping, or an unrecognisable revisit).
    """
    sim = np.asarray(sim, dtype=float)
    if sim.ndim != 2 or sim.shape != (len(test.yaw), len(prior.yaw)):
        raise ValueError(f"sim has shape {sim.shape} for {len(test.yaw)} test keyframes and {len(prior.yaw)} map indices")
    gt = ground_truth(test, prior, params.gt_radius, params.gt_heading_deg)
    near = nearest_mapping_distance(test, prior.take(np.arange(n_mapping)))
    if np.all(near > params.halo):
        m = measure_novel(sim, n_mapping, tau_a=params.tau_a, la=params.la)
        reason = NO_FULL_WINDOW if m is None else (BELOW_TAU_A if m.type is None else None)
        return Verdict(NOVEL, gt, (), m, reason)
    members = gt[-1]
    if not members:
        return Verdict(NEITHER, gt, (), None, PARTIAL)
    recognition = at_precision(np.max(sim[-1, list(members)]))
    if recognition < params.t2:
        return Verdict(NEITHER, gt, (), None, UNRECOGNISABLE, recognition)
    if route_to_gt is None:
        if route is None:
            raise ValueError("a revisit needs route distances (route or route_to_gt)")
        route_to_gt = np.min(np.asarray(route, dtype=float)[:, list(members)], axis=1)
    if callable(route_to_gt):
        route_to_gt = route_to_gt(members)
    r2g = np.asarray(route_to_gt, dtype=float)
    m = measure_revisit(sim, members, r2g, n_mapping, alpha=params.alpha, la=params.la, halo=params.halo)
    return Verdict(REVISIT, gt, tuple(float(x) for x in r2g), m, NO_FULL_WINDOW if m is None else None, recognition)
