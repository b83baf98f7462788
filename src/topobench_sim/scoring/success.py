"""Success of a prediction for the last test keyframe (DESIGN §3)."""

from __future__ import annotations

from typing import Iterable, Sequence

import numpy as np

from topobench_sim.records import Case


def route_to_gt(route: np.ndarray, gt_last: Iterable[int]) -> np.ndarray:
    """Route distance from every map index to the nearest member of the last test keyframe's ground truth."""
    members = list(gt_last)
    if not members:
        return np.zeros(0)
    return np.min(np.asarray(route, dtype=float)[:, members], axis=1)


def prediction_success(pred: int, case: Case, d: float) -> bool:
    """Revisit: a match within route distance d of the true place. Novel: no mapping keyframe —
    abstain (−1), or in the loop variant a keyframe of the robot's own intermediate path (map index
    ≥ the number of mapping keyframes), which is no aliasing error."""
    if not case.is_revisit:
        return pred == -1 or pred >= case.n_mapping
    return pred >= 0 and case.route_to_gt[pred] <= d


def success_matrix(pred: np.ndarray, cases: Sequence[Case], d: float | np.ndarray) -> np.ndarray:
    """Success of every prediction of a (cases × taus) matrix of map indices or −1, in one gather.
    `d` is one success radius, or one per case (splits merged from indoor and outdoor sources)."""
    pred = np.asarray(pred)
    if pred.ndim != 2 or pred.shape[0] != len(cases):
        raise ValueError(f"pred has shape {pred.shape}, expected ({len(cases)}, n_taus)")
    n_max = max((c.n_map for c in cases), default=0)
    dist = np.full((len(cases), max(n_max, 1)), np.inf)
    novel = np.zeros(len(cases), dtype=bool)
    n_mapping = np.array([c.n_mapping for c in cases], dtype=np.int64)
    for i, c in enumerate(cases):
        if c.is_revisit:
            dist[i, :c.n_map] = c.route_to_gt
        else:
            novel[i] = True
        bad = (pred[i] < -1) | (pred[i] >= c.n_map)
        if bad.any():
            raise ValueError(f"case {c.id}: prediction {int(pred[i][bad][0])} is not −1 or a map index < {c.n_map}")
    gathered = np.take_along_axis(dist, np.clip(pred, 0, None), axis=1)
    radius = np.broadcast_to(np.asarray(d, dtype=float), (len(cases),))[:, None]
    hit = (pred >= 0) & (gathered <= radius)
    rejected = (pred == -1) | (pred >= n_mapping[:, None])
    return np.where(novel[:, None], rejected, hit)
