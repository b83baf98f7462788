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


def prediction_success(pred: int, route_to_gt: Sequence[float], d: float) -> bool:
    """Revisit (route_to_gt non-empty): a match within route distance d of the true place. Novel: abstain (−1)."""
    if len(route_to_gt) == 0:
        return pred == -1
    return pred >= 0 and route_to_gt[pred] <= d


def success_matrix(pred: np.ndarray, cases: Sequence[Case], d: float | np.ndarray) -> np.ndarray:
    """Success of every prediction of a (cases × taus) matrix of map indices or −1, in one gather.
    `d` is one success radius, or one per case (splits merged from indoor and outdoor sources)."""
    pred = np.asarray(pred)
    if pred.ndim != 2 or pred.shape[0] != len(cases):
        raise ValueError(f"pred has shape {pred.shape}, expected ({len(cases)}, n_taus)")
    n_max = max((c.n_map for c in cases), default=0)
    dist = np.full((len(cases), max(n_max, 1)), np.inf)
    novel = np.zeros(len(cases), dtype=bool)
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
    return np.where(novel[:, None], pred == -1, hit)
