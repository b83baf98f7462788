"""Type a case from its similarity matrix, ground truth and route distances (DESIGN §3)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np


def sequence_similarity(sim: np.ndarray, la: int = 2) -> np.ndarray:
    """Sim_j for every map index j: the mean of sim(t_{L−k}, m_{j−k}) over k < L_a.

    Near the map start (j < L_a − 1), and for test sequences shorter than L_a, the mean runs
    over the pairs that exist, so every map index has a score.
    """
    sim = np.asarray(sim, dtype=float)
    n_test, n_map = sim.shape
    depth = min(la, n_test)
    total = np.zeros(n_map)
    count = np.zeros(n_map)
    for k in range(depth):
        row = sim[n_test - 1 - k]
        total[k:] += row[: n_map - k]
        count[k:] += 1
    return total / count


@dataclass(frozen=True)
class CaseMeasure:
    """The measured ambiguity of one case.

    `type` is None for a novel sequence whose best score is below τ_a (not a benchmark case).
    `s_minus`, `ratio` and `distractor` are None for a revisit with no map index outside the
    halo; `ratio` is also None when S⁺ ≤ 0 (then the case counts as A+P).
    """

    type: str | None
    s_plus: float | None
    s_minus: float | None
    ratio: float | None
    distractor: int | None


def classify_case(sim: np.ndarray, gt_sets: Sequence[Sequence[int]], route: np.ndarray | None, *,
                  alpha: float = 0.9, tau_a: float = 0.35, la: int = 2, halo: float = 3.0,
                  route_to_gt: np.ndarray | None = None) -> CaseMeasure:
    """Measure S⁺, S⁻ and r = S⁻/S⁺ of a case and type it A+P, P.O., A.O. (or None).

    `sim` is the L×N similarity of test to map keyframes, `gt_sets` one collection of map
    indices per test keyframe (empty: novel place), `route` the N×N route distances between
    map keyframes. The distractor is the best map index farther than `halo` from every
    ground-truth member (any index for a novel case). Instead of `route`, a case's stored
    `route_to_gt` (distance of each map index to the nearest ground-truth member) gives the
    same answer: that is how anyone re-derives a stored case's type.
    """
    sim = np.asarray(sim, dtype=float)
    if sim.ndim != 2 or len(gt_sets) != sim.shape[0]:
        raise ValueError(f"sim has shape {sim.shape} but there are {len(gt_sets)} ground-truth sets")
    seq = sequence_similarity(sim, la)
    members = sorted(set(int(j) for j in gt_sets[-1]))
    if not members:
        j = int(np.argmax(seq))
        s_minus = float(seq[j])
        return CaseMeasure("A.O." if s_minus >= tau_a else None, None, s_minus, None, j)
    s_plus = float(np.max(seq[members]))
    if route_to_gt is None:
        route_to_gt = np.min(np.asarray(route, dtype=float)[:, members], axis=1)
    outside = np.asarray(route_to_gt, dtype=float) > halo
    if not outside.any():
        return CaseMeasure("P.O.", s_plus, None, None, None)
    cand = np.where(outside, seq, -np.inf)
    j = int(np.argmax(cand))
    s_minus = float(seq[j])
    if s_plus <= 0:
        return CaseMeasure("A+P", s_plus, s_minus, None, j)
    ratio = s_minus / s_plus
    return CaseMeasure("A+P" if ratio >= alpha else "P.O.", s_plus, s_minus, ratio, j)
