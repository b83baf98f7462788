"""The learned-descriptor baselines: greedy matching (GM), sequence matching (SM-Med, SM-All) and
belief update (PBU). Parameters: shared/reference/baselines.md, defaults from the reference release."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from topobench_sim.mappers.base import CaseView, MapperOutput, hold_last


@dataclass(frozen=True)
class GreedyMatching:
    """GM: per test keyframe the best node (ties: lowest index); accepted when its similarity is
    strictly above τ, else the previous localization stands (initially none)."""

    name: str = "gm"
    score_range: tuple[float, float] = (0.0, 1.0)

    def run(self, view: CaseView, taus: np.ndarray) -> MapperOutput:  # noqa: D102
        sim = view.test_sim
        best = np.argmax(sim, axis=1)
        score = sim[np.arange(len(best)), best]
        per_frame = hold_last(score[None, :] > taus[:, None], best)
        return MapperOutput(per_frame[:, -1], per_frame)


def _windows(view: CaseView, h: int) -> np.ndarray:
    """(L, h+1, N+I): sim(q − k, j − k) for each test keyframe q, window offset k and node j; NaN where
    the window runs off the stream's start (map keyframes are not queries) or off the map's start."""
    sim = view.sim  # rows: intermediate then test keyframes
    rows, n_nodes = sim.shape
    out = np.full((view.n_test, h + 1, n_nodes), np.nan)
    for t in range(view.n_test):
        q = view.n_inter + t
        for k in range(h + 1):
            if q - k < 0:
                break
            out[t, k, k:] = sim[q - k, : n_nodes - k]
    return out


@dataclass(frozen=True)
class SequenceMatching:
    """SM: the current keyframe and the previous h (window h+1) matched diagonally against the map.

    'median' (SM-Med): score = median of the window's similarities, accept the best node if ≥ τ.
    'all' (SM-All): every similarity of the window must reach τ; among such nodes the best mean.
    """

    rule: str = "median"
    h: int = 9
    name: str = "sm-med"
    score_range: tuple[float, float] = (0.0, 1.0)

    def run(self, view: CaseView, taus: np.ndarray) -> MapperOutput:  # noqa: D102
        win = _windows(view, self.h)
        if self.rule == "median":
            score = np.nanmedian(win, axis=1)  # (L, nodes)
            score = np.where(np.isnan(score), -np.inf, score)
            best = np.argmax(score, axis=1)
            top = score[np.arange(len(best)), best]
            per_frame = hold_last(top[None, :] >= taus[:, None], best)
            return MapperOutput(per_frame[:, -1], per_frame)
        low = np.nanmin(win, axis=1)
        mean = np.nanmean(win, axis=1)
        low = np.where(np.isnan(low), -np.inf, low)
        # For each τ: nodes whose whole window reaches τ; the best mean among them.
        ok = low[None, :, :] >= taus[:, None, None]                   # (T, L, nodes)
        masked = np.where(ok, mean[None, :, :], -np.inf)
        best = np.argmax(masked, axis=2)                              # (T, L)
        accept = np.take_along_axis(masked, best[..., None], axis=2)[..., 0] > -np.inf
        per_frame = hold_last(accept, best)
        return MapperOutput(per_frame[:, -1], per_frame)


@dataclass(frozen=True)
class BeliefUpdate:
    """PBU: a belief over the nodes. Transition weight α within w_u nodes, β beyond; likelihood a
    softmax of sharpness κ over similarities; emit the most probable node when its posterior ≥ η and
    its similarity is above τ. The belief runs through the intermediate keyframes too (loop variant)."""

    alpha: float = 1.0
    beta: float = 1e-6
    w_u: int = 7
    kappa: float = 15.0
    eta: float = 0.3
    name: str = "pbu"
    score_range: tuple[float, float] = (0.0, 1.0)

    def _predict(self, b: np.ndarray) -> np.ndarray:
        c = np.r_[0.0, np.cumsum(b)]
        n = len(b)
        lo = np.clip(np.arange(n) - self.w_u, 0, n)
        hi = np.clip(np.arange(n) + self.w_u + 1, 0, n)
        near = c[hi] - c[lo]
        out = self.alpha * near + self.beta * (c[-1] - near)
        return out / out.sum()

    def run(self, view: CaseView, taus: np.ndarray) -> MapperOutput:  # noqa: D102
        n_nodes = view.n_prior
        b = np.full(n_nodes, 1.0 / n_nodes)
        best, post_best, sim_best = [], [], []
        for row, q in enumerate(view.sim):
            b = self._predict(b)
            lik = np.exp(self.kappa * (q - q.max()))
            b = b * lik / np.sum(b * lik)
            if row >= view.n_inter:
                j = int(np.argmax(b))
                best.append(j)
                post_best.append(b[j])
                sim_best.append(q[j])
        best, post_best, sim_best = np.array(best), np.array(post_best), np.array(sim_best)
        accept = (post_best[None, :] >= self.eta) & (sim_best[None, :] > taus[:, None])
        per_frame = hold_last(accept, best)
        return MapperOutput(per_frame[:, -1], per_frame)
