"""Re-derive a stored case from the traversals' poses and the typing model's descriptors alone: the
window kernel run again on the case's rows, never on its stored `gt` or type (DESIGN §3)."""

from __future__ import annotations

from typing import Callable, Mapping

import numpy as np

from topobench_sim.ambiguity.classify import similarity
from topobench_sim.ambiguity.mining import travel_route
from topobench_sim.ambiguity.window import Poses, Verdict, judge_window
from topobench_sim.records import Case, MeasureParams, SeqRef


def _rows(ref: SeqRef) -> np.ndarray:
    return np.asarray(ref.frames, dtype=np.intp)


def case_similarity(case: Case, descriptors: Mapping[str, np.ndarray]) -> np.ndarray:
    """The L×(N+I) similarity of the case's test keyframes to its map followed by intermediate keyframes."""
    prior = [descriptors[case.map.traversal][_rows(case.map)]]
    if case.intermediate.frames:
        prior.append(descriptors[case.intermediate.traversal][_rows(case.intermediate)])
    return similarity(descriptors[case.test.traversal][_rows(case.test)], np.concatenate(prior))


def case_poses(case: Case, poses: Mapping[str, Poses]) -> tuple[Poses, Poses]:
    """(test keyframe poses, map-index poses) of a case from its traversals' poses."""
    parts = [poses[case.map.traversal].take(_rows(case.map))]
    if case.intermediate.frames:
        parts.append(poses[case.intermediate.traversal].take(_rows(case.intermediate)))
    return poses[case.test.traversal].take(_rows(case.test)), Poses.concat(*parts)


RouteFn = Callable[[Poses, tuple[int, ...]], np.ndarray]


def oracle_route(oracle, targets: np.ndarray | None = None) -> RouteFn:
    """route(prior poses, members) on a world's floor plan: the geodesic (`oracle.distances`, between the
    poses' points: x, y, or x, y, z through a building's lift) from every map index to the nearest member.
    With `targets` — every position a prior can hold, such as all frames of an environment's traversals,
    with as many coordinates as the poses' points — each member's route search runs once, to all of them,
    and is read again by later calls (the same numbers: one search per source, read at other cells); a
    prior with a position outside them is measured directly."""
    if targets is None:
        return lambda prior, members: oracle.distances(prior.points[list(members)], prior.points).min(axis=0)
    targets = np.asarray(targets, dtype=float)
    targets = targets.reshape(-1, targets.shape[-1] if targets.ndim == 2 else 2)
    column = {tuple(float(v) for v in p): i for i, p in enumerate(targets)}
    fields: dict[tuple[float, ...], np.ndarray] = {}

    def route(prior: Poses, members: tuple[int, ...]) -> np.ndarray:
        pts = prior.points
        cols = [column.get(tuple(float(v) for v in p)) if len(p) == targets.shape[1] else None for p in pts]
        if any(c is None for c in cols):
            return oracle.distances(pts[list(members)], pts).min(axis=0)
        rows = []
        for m in members:
            key = tuple(float(v) for v in pts[m])
            if key not in fields:
                fields[key] = oracle.distances(pts[m:m + 1], targets)[0]
            rows.append(fields[key][cols])
        return np.min(rows, axis=0)

    return route


def travelled_route(case: Case, travelled: Mapping[str, np.ndarray]) -> RouteFn:
    """route(prior poses, members) for real data (`mining.travel_route`): |Δs| within the map or within
    the intermediate stretch, the straight line between them (3D where the poses carry z); `travelled`
    is each traversal's `s`."""
    s = np.r_[np.asarray(travelled[case.map.traversal], float)[list(case.map.frames)],
              np.asarray(travelled[case.intermediate.traversal], float)[list(case.intermediate.frames)]
              if case.intermediate.frames else np.zeros(0)]
    segment = np.r_[np.zeros(len(case.map.frames)), np.ones(len(case.intermediate.frames))]
    return lambda prior, members: travel_route(s, prior.xy, segment, prior.z)[:, list(members)].min(axis=1)


def rederive(case: Case, poses: Mapping[str, Poses], descriptors: Mapping[str, np.ndarray],
             params: MeasureParams,
             route: Callable[[Poses, tuple[int, ...]], np.ndarray] | None = None) -> Verdict:
    """The kernel's verdict on a stored case. Route distances (a revisit's halo) are measured by
    `route(prior poses, ground-truth members)` — from the world's floor plan or along the traversal,
    as `topobench verify` does — or, without it, read from the case's `route_to_gt` (zeros for a case
    stored as novel, whose verdict then differs in kind anyway)."""
    test, prior = case_poses(case, poses)
    if route is not None:
        r2g = lambda members: route(prior, members)  # noqa: E731
    else:
        r2g = np.asarray(case.route_to_gt, dtype=float) if case.route_to_gt else np.zeros(len(prior.yaw))
    return judge_window(case_similarity(case, descriptors), test, prior, case.n_mapping, params, route_to_gt=r2g)


AGREEMENT_COLUMNS = ("A+P", "P.O.", "A.O.", "not a case")


def type_confusion(cases, poses: Mapping[str, Poses], descriptors: Mapping[str, np.ndarray],
                   params: MeasureParams) -> np.ndarray:
    """(3, 4) counts: rows the stored types (CASE_TYPES order), columns the type the same windows get
    under other descriptors (a second VPR model), or 'not a case' — the paper's argument that
    ambiguity belongs to the place, not to the model, measured on one split."""
    from topobench_sim.records import CASE_TYPES

    out = np.zeros((len(CASE_TYPES), len(AGREEMENT_COLUMNS)), dtype=np.int64)
    for c in cases:
        t = rederive(c, poses, descriptors, params).type
        out[CASE_TYPES.index(c.type), AGREEMENT_COLUMNS.index(t if t is not None else "not a case")] += 1
    return out
