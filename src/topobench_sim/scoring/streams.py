"""A per-keyframe score stream turned into decisions over a τ grid, in one pass (DESIGN §3, Processing):
after each test keyframe the proposed node is accepted when its score reaches τ, else the previous
localization stands (initially none) — the rule the built-in mappers follow."""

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
    """(cases, taus, L) localization after each test keyframe: the latest node whose score was ≥ τ."""
    node, score, taus = np.asarray(node), np.asarray(score, float), np.asarray(taus, float)
    accept = (node[:, None, :] >= 0) & (score[:, None, :] >= taus[None, :, None])   # (C, T, L)
    idx = np.where(accept, np.arange(node.shape[1])[None, None, :], -1)
    last = np.maximum.accumulate(idx, axis=2)
    chosen = np.take_along_axis(np.broadcast_to(node[:, None, :], accept.shape), np.maximum(last, 0), axis=2)
    return np.where(last >= 0, chosen, -1)
