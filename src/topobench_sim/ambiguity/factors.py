"""Difficulty factors of a case (docs/protocol.md, "Why is a case hard?"), measured from the stored poses
and the typing model's descriptors, never from what a generator planned:

- `aliased_extent`: for how many test keyframes, counted back from the window's end, the window that
  ends there is still of the case's aliased type (A+P for revisits, A.O. for novel cases), each judged
  by the window kernel (`judge_window`) on the same map;
- `viewpoint_gap`: the medians, over the test keyframes with ground truth in the mapping sequence, of
  the lateral offset (horizontal) from and the yaw difference to the nearest mapping keyframe (3D) of
  that ground truth — on the same storey, since ground truth is 3D within 1.5 m;
- `spacing_ratio`: the median keyframe step (travelled distance `s`, which a lift ride does not add
  to) of the test sequence over that of the mapping sequence;
- `condition_pair`: the map's and the test traversal's condition.

Every stored value is rounded to a fixed precision, so the same poses and descriptors give the same
bytes. Position maths lives in `relative_offset` alone (3D where the poses carry z, DESIGN §3).
Pure: arrays in, records out."""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Callable, Mapping, Sequence

import numpy as np

from topobench_sim.ambiguity.classify import at_precision
from topobench_sim.ambiguity.rederive import RouteFn, case_poses, case_similarity
from topobench_sim.ambiguity.window import Poses, frame_poses, ground_truth, nearest_mapping_distance, pairwise_distance
from topobench_sim.records import Case, Factors, MeasureParams, Traversal, ViewpointGap

FACTOR_DECIMALS = 6  # metres, degrees and ratios: 1 µm and 1e-6° are far below what any pose source resolves
# Two computations of a pose factor from the same poses agree within its last stored digit (another
# host's trigonometry may differ in its last bit, which can move the rounding by one unit).
FACTOR_TOL = 1.5 * 10.0 ** -FACTOR_DECIMALS


def factor_precision(x: float) -> float:
    """A factor value rounded to `FACTOR_DECIMALS`, as cases.jsonl stores it."""
    return float(np.round(float(x), FACTOR_DECIMALS))


def relative_offset(points: Poses, refs: Poses) -> tuple[np.ndarray, np.ndarray]:
    """(distance, lateral) of every point from every reference pose, each (n_points, n_refs), in metres:
    the straight-line distance (3D where both carry z, as ground truth measures it: window.py
    `pairwise_distance`), and |the offset's horizontal component perpendicular to the reference's
    heading| (a camera's height above the floor is no sideways step). The one place where positions
    are compared for the factors."""
    p, r = np.asarray(points.xy, float).reshape(-1, 2), np.asarray(refs.xy, float).reshape(-1, 2)
    d = p[:, None, :] - r[None, :, :]
    yaw = np.asarray(refs.yaw, float)[None, :]
    lateral = np.abs(-np.sin(yaw) * d[..., 0] + np.cos(yaw) * d[..., 1])
    return pairwise_distance(points.points, refs.points), lateral


def heading_difference_deg(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """|a − b| of headings in radians, wrapped to [0°, 180°]."""
    return np.degrees(np.abs(np.angle(np.exp(1j * (np.asarray(a, float) - np.asarray(b, float))))))


def window_sequence_similarity(sim: np.ndarray, la: int, n_mapping: int) -> np.ndarray:
    """(L, M): row e holds Sim_j of the window made of the first e + 1 test keyframes (its last L_a keyframes
    against the map keyframes ending at j), computed as `classify.sequence_similarity` computes it for
    that window; NaN where a window is not full (and in every row e < L_a − 1)."""
    sim = np.asarray(sim, dtype=float)
    n_test, n_map = sim.shape
    out = np.full((n_test, n_map), np.nan)
    if la < 1 or n_test < la:
        return out
    ends = np.arange(la - 1, n_test)
    total = np.zeros((len(ends), n_map))
    for k in range(la):
        total[:, k:] += sim[ends - k, : n_map - k]
    j = np.arange(n_map)
    full = j - (la - 1) >= np.where(j < n_mapping, 0, n_mapping)
    out[la - 1:, full] = total[:, full] / la
    return out


def _best(seq: np.ndarray, allowed: np.ndarray) -> np.ndarray:
    """Per row, the highest full-window score among `allowed` at stored precision (−inf where there is none)."""
    return np.where(allowed & ~np.isnan(seq), at_precision(np.nan_to_num(seq)), -np.inf).max(axis=1, initial=-np.inf)


def _routes(members: Sequence[tuple[int, ...]], n_map: int, route: np.ndarray | None,
            route_to_gt: Callable[[tuple[int, ...]], np.ndarray] | None) -> np.ndarray:
    """(L, M) route distance of every map index to the nearest member of each test keyframe's ground truth
    (inf where it has none). Each map index that is a member anywhere is measured once, on its own: the
    distance to the nearest member of a set is the least of its members' (so the same numbers as
    measuring the set, with one route search per member instead of one per member and set)."""
    out = np.full((len(members), n_map), np.inf)
    single: dict[int, np.ndarray] = {}
    for g in members:
        for m in g:
            if m in single:
                continue
            if route_to_gt is not None:
                single[m] = np.asarray(route_to_gt((m,)), dtype=float).reshape(n_map)
            elif route is not None:
                single[m] = np.asarray(route, dtype=float)[:, m]
            else:
                raise ValueError("a revisit's windows need route distances (route or route_to_gt)")
    for e, g in enumerate(members):
        if g:
            out[e] = np.min([single[m] for m in g], axis=0)
    return out


def window_types(sim: np.ndarray, test: Poses, prior: Poses, n_mapping: int, params: MeasureParams, *,
                 route: np.ndarray | None = None,
                 route_to_gt: Callable[[tuple[int, ...]], np.ndarray] | None = None) -> tuple[str | None, ...]:
    """Per test keyframe i = 1…L, the type the window kernel gives the window made of test keyframes 1…i
    against the same map (None where that window is no case, and for i < L_a). Vectorised over i; equal
    to running `judge_window` on every prefix (tests/ambiguity/test_factors.py runs both). Route distances
    as for `judge_window`: the M×M `route`, or a function of the ground-truth members; only revisit
    windows use them."""
    sim = np.asarray(sim, dtype=float)
    n_test, n_map = sim.shape
    if n_test != len(test.yaw) or n_map != len(prior.yaw):
        raise ValueError(f"sim has shape {sim.shape} for {len(test.yaw)} test keyframes and {len(prior.yaw)} map indices")
    p = params
    seq = window_sequence_similarity(sim, p.la, n_mapping)
    gt = ground_truth(test, prior, p.gt_radius, p.gt_heading_deg)
    novel = np.minimum.accumulate(nearest_mapping_distance(test, prior.take(np.arange(n_mapping)))) > p.halo
    j = np.arange(n_map)
    s_novel = _best(seq, np.broadcast_to(j < n_mapping, seq.shape))
    inside = np.zeros((n_test, n_map), bool)
    for e, g in enumerate(gt):
        inside[e, list(g)] = True
    recognised = np.array([bool(g) and at_precision(np.max(sim[e, list(g)])) >= p.t2 for e, g in enumerate(gt)])
    revisit = ~novel & recognised
    r2g = _routes([g if revisit[e] and e >= p.la - 1 else () for e, g in enumerate(gt)], n_map, route, route_to_gt)
    s_plus, s_minus = _best(seq, inside), _best(seq, r2g > p.halo)
    out: list[str | None] = []
    for e in range(n_test):
        if e < p.la - 1:
            out.append(None)
        elif novel[e]:
            out.append("A.O." if np.isfinite(s_novel[e]) and s_novel[e] >= p.tau_a else None)
        elif not revisit[e] or not np.isfinite(s_plus[e]):
            out.append(None)
        elif not np.isfinite(s_minus[e]):
            out.append("P.O.")
        elif s_plus[e] <= 0:
            out.append("A+P")
        else:
            out.append("A+P" if at_precision(s_minus[e] / s_plus[e]) >= p.alpha else "P.O.")
    return tuple(out)


def aliased_extent(types: Sequence[str | None]) -> int:
    """How many windows, counted back from the last (`window_types`), are of the aliased type of the
    whole window — A.O. for a novel case, A+P for a revisit — without a break: 0 for P.O. (and for no
    case), at most L − L_a + 1."""
    want = "A.O." if types and types[-1] == "A.O." else "A+P"
    n = 0
    for t in reversed(types):
        if t != want:
            break
        n += 1
    return n


def viewpoint_gap(test: Poses, prior: Poses, gt: Sequence[Sequence[int]], n_mapping: int) -> ViewpointGap | None:
    """Medians over the test keyframes whose ground truth holds a mapping keyframe: the lateral offset
    (m, horizontal) from the nearest such member (by position, 3D: a member is on the test keyframe's
    storey) and the |yaw difference| (°) to it; None when no test keyframe has one. Intermediate
    keyframes are left out: they are the robot's own path a moment ago, not the map's view of the place."""
    dist, lateral = relative_offset(test, prior)
    lat, yaw = [], []
    for e, g in enumerate(gt):
        members = [m for m in g if m < n_mapping]
        if not members:
            continue
        k = members[int(np.argmin(dist[e, members]))]
        lat.append(lateral[e, k])
        yaw.append(float(heading_difference_deg(test.yaw[e], prior.yaw[k])))
    if not lat:
        return None
    return ViewpointGap(factor_precision(np.median(lat)), factor_precision(np.median(yaw)))


def spacing_ratio(test_s: np.ndarray, map_s: np.ndarray) -> float | None:
    """Median step (travelled distance between consecutive keyframes: a lift ride's keyframes add none,
    the robot stands in the car) of the test sequence over that of the mapping sequence; None when
    either has fewer than two keyframes or the map's median step is 0."""
    ts, ms = np.diff(np.asarray(test_s, float)), np.diff(np.asarray(map_s, float))
    if len(ts) == 0 or len(ms) == 0 or np.median(ms) <= 0:
        return None
    return factor_precision(np.median(ts) / np.median(ms))


@dataclass(frozen=True)
class FactorSources:
    """What a split's factors are measured from, by traversal name: every frame's pose (x, y, z, yaw) and
    travelled distance `s` (frames.csv), the typing model's descriptor rows, and the condition (meta.json)."""

    poses: Mapping[str, Poses]
    travelled: Mapping[str, np.ndarray]
    descriptors: Mapping[str, np.ndarray]
    conditions: Mapping[str, str]


def traversal_sources(traversals: Sequence[Traversal], descriptors: Mapping[str, np.ndarray]) -> FactorSources:
    """The factor sources of traversals (their frames and meta) and their typing descriptors."""
    return FactorSources(poses={t.name: frame_poses(t.frames) for t in traversals},
                         travelled={t.name: np.array([f.s for f in t.frames], float) for t in traversals},
                         descriptors=descriptors, conditions={t.name: t.meta.condition for t in traversals})


def case_extent(case: Case, src: FactorSources, params: MeasureParams, route: RouteFn | None = None) -> int:
    """The aliased extent of a stored case: the window kernel run on every prefix of its test sequence
    (`window_types`). `route(prior poses, members)` measures route distances, which a revisit's windows
    need (from the world's floor plan, or along the traversal: `rederive.oracle_route`,
    `rederive.travelled_route`); a novel case's do not."""
    if case.is_revisit and route is None:
        raise ValueError(f"{case.id}: a revisit's aliased extent needs route distances")
    test, prior = case_poses(case, src.poses)
    r2g = None if route is None else (lambda members: route(prior, members))
    return aliased_extent(window_types(case_similarity(case, src.descriptors), test, prior, case.n_mapping, params,
                                       route_to_gt=r2g))


def pose_factors(case: Case, src: FactorSources, params: MeasureParams) -> Factors:
    """The factors of a stored case that come from poses and meta.json alone — viewpoint gap, spacing
    ratio, condition pair — with `aliased_extent` 0 (`case_factors` fills it in)."""
    test, prior = case_poses(case, src.poses)
    gt = ground_truth(test, prior, params.gt_radius, params.gt_heading_deg)
    s_test = np.asarray(src.travelled[case.test.traversal], float)[list(case.test.frames)]
    s_map = np.asarray(src.travelled[case.map.traversal], float)[list(case.map.frames)]
    return Factors(aliased_extent=0, viewpoint_gap=viewpoint_gap(test, prior, gt, case.n_mapping),
                   spacing_ratio=spacing_ratio(s_test, s_map),
                   condition_pair=(src.conditions[case.map.traversal], src.conditions[case.test.traversal]))


def case_factors(case: Case, src: FactorSources, params: MeasureParams, route: RouteFn | None = None) -> Factors:
    """Every factor of a stored case from its traversals alone (`src`) — the one function generation,
    mining and `topobench verify` call."""
    return replace(pose_factors(case, src, params), aliased_extent=case_extent(case, src, params, route))
