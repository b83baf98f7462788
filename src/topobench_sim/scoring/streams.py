"""A per-keyframe score stream turned into decisions over a τ grid, in one pass (DESIGN §3, Processing):
after each test keyframe the proposed node is accepted when its score is above τ, else the previous
localization stands (initially none) — greedy matching's rule, applied to any mapper's proposals."""

from __future__ import annotations

import numpy as np


def stream_taus(score: np.ndarray, n: int = 101, score_range: tuple[float, float] | None = None) -> np.ndarray:
    """n thresholds evenly spaced over `score_range` — the mapper's declared range — or, without one,
    over the range of the stream's finite scores."""
    if score_range is None:
        finite = score[np.isfinite(score)]
        score_range = (float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0)
    lo, hi = score_range
    if hi <= lo:
        hi = lo + 1.0
    return np.round(np.linspace(lo, hi, n), 10)


def stream_decisions(node: np.ndarray, score: np.ndarray, taus: np.ndarray) -> np.ndarray:
    """(cases, taus, L) localization after each test keyframe: the latest node whose score was above τ
    (strictly, as greedy matching accepts: a score equal to τ is not enough)."""
    from topobench_sim.mappers.base import hold_last

    node, score, taus = np.asarray(node), np.asarray(score, float), np.asarray(taus, float)
    accept = (node[:, None, :] >= 0) & (score[:, None, :] > taus[None, :, None])   # (C, T, L)
    choice = np.broadcast_to(node[:, None, :], accept.shape)
    length = accept.shape[2]
    return hold_last(accept.reshape(-1, length), choice.reshape(-1, length)).reshape(accept.shape)
