"""Measured ambiguity of a window (DESIGN §3): sequence similarity, true and distractor scores, the ratio.

Every score is computed in float64 from the float32 descriptors (their products are exact there, so
a host's BLAS kernels change a sum by 1e-15 at most) and rounded to `DECIMALS` before it is compared
with a threshold or stored: a case's type follows from the numbers cases.jsonl holds, and no
summation order on any host turns a decision (docs/protocol.md, "Reproducing a split")."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np


DECIMALS = 9  # the precision of every stored score, and of every comparison with a threshold


def at_precision(x):
    """A score (or an array of them) rounded to `DECIMALS`, as it is stored and compared with thresholds."""
    return float(np.round(float(x), DECIMALS)) if np.ndim(x) == 0 else np.round(np.asarray(x, float), DECIMALS)


def similarity(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """sim of every row of `a` with every row of `b` (L2-normalised descriptors), in float64."""
    return np.asarray(a, dtype=np.float64) @ np.asarray(b, dtype=np.float64).T


def sequence_similarity(sim: np.ndarray, la: int = 2, n_mapping: int | None = None) -> np.ndarray:
    """Sim_j for every map index j: the mean of sim(t_{L−k}, m_{j−k}) over k < L_a; NaN where the window is not full.

    Only full windows count: the L_a map keyframes j−L_a+1…j must exist and lie in one segment — all
    mapping keyframes (j < n_mapping) or all intermediate ones (j ≥ n_mapping) — and the test sequence
    must have at least L_a keyframes. `n_mapping` defaults to every column being a mapping keyframe.
    """
    sim = np.asarray(sim, dtype=float)
    n_test, n_map = sim.shape
    out = np.full(n_map, np.nan)
    if n_test < la or la < 1:
        return out
    total = np.zeros(n_map)
    for k in range(la):
        total[k:] += sim[n_test - 1 - k, : n_map - k]
    j = np.arange(n_map)
    n_mapping = n_map if n_mapping is None else int(n_mapping)
    start = np.where(j < n_mapping, 0, n_mapping)
    full = j - (la - 1) >= start
    out[full] = total[full] / la
    return out


@dataclass(frozen=True)
class CaseMeasure:
    """The measured ambiguity of one window.

    `type` is None for a novel window whose best score is below τ_a (not a benchmark case).
    `s_minus`, `ratio` and `distractor` are None for a revisit with no full window outside the
    halo; `ratio` is also None when S⁺ ≤ 0 (then the case counts as A+P).
    """

    type: str | None
    s_plus: float | None
    s_minus: float | None
    ratio: float | None
    distractor: int | None


def _best(seq: np.ndarray, allowed: np.ndarray) -> int | None:
    """Index of the highest full-window score among `allowed`, compared at `DECIMALS` (ties: lowest
    index), or None."""
    cand = np.where(allowed & ~np.isnan(seq), at_precision(np.nan_to_num(seq)), -np.inf)
    if not np.isfinite(cand).any():
        return None
    return int(np.argmax(cand))


def measure_novel(sim: np.ndarray, n_mapping: int, *, tau_a: float, la: int) -> CaseMeasure | None:
    """S⁻ of a novel window: the best full-window score over the mapping keyframes (the robot's own
    intermediate path is no distractor); A.O. when S⁻ ≥ τ_a. None when no full window exists."""
    seq = sequence_similarity(sim, la, n_mapping)
    j = _best(seq, np.arange(len(seq)) < n_mapping)
    if j is None:
        return None
    s_minus = at_precision(seq[j])
    return CaseMeasure("A.O." if s_minus >= tau_a else None, None, s_minus, None, j)


def measure_revisit(sim: np.ndarray, members: Sequence[int], route_to_gt: np.ndarray, n_mapping: int, *,
                    alpha: float, la: int, halo: float) -> CaseMeasure | None:
    """S⁺ over the last test keyframe's ground truth, S⁻ over map indices farther than the halo from
    every member, r = S⁻/S⁺ (of the rounded scores, rounded again), and the type (A+P when r ≥ α).
    None when no member has a full window."""
    seq = sequence_similarity(sim, la, n_mapping)
    inside = np.zeros(len(seq), bool)
    inside[list(members)] = True
    jp = _best(seq, inside)
    if jp is None:
        return None
    s_plus = at_precision(seq[jp])
    j = _best(seq, np.asarray(route_to_gt, dtype=float) > halo)
    if j is None:
        return CaseMeasure("P.O.", s_plus, None, None, None)
    s_minus = at_precision(seq[j])
    if s_plus <= 0:
        return CaseMeasure("A+P", s_plus, s_minus, None, j)
    ratio = at_precision(s_minus / s_plus)
    return CaseMeasure("A+P" if ratio >= alpha else "P.O.", s_plus, s_minus, ratio, j)
