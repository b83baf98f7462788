"""The learned-descriptor baselines: greedy matching (GM), sequence matching (SM-Med, SM-All) and
belief update (PBU). Parameters: shared/reference/baselines.md, defaults from the reference release."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterator

import numpy as np

from topobench_sim.mappers.base import CaseView, MapperOutput, hold_last


@dataclass(frozen=True)
class GreedyMatching:
    """GM: per test keyframe the best node (ties: lowest index); accepted when its similarity is
    strictly above τ, else the previous localization stands (initially none)."""

    name: str = "gm"
    score_range: tuple[float, float] = (0.0, 1.0)
    score_label: str = "best similarity"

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

    @property
    def score_label(self) -> str:
        """What τ thresholds under this rule (the curves' axis)."""
        return "median window similarity" if self.rule == "median" else "window similarity (all ≥ τ)"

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


def _segment_bounds(n_map: int, n_exist: int, w_u: int) -> tuple[np.ndarray, np.ndarray]:
    """For each existing node j: [lo, hi) of the nodes within w_u of it in index *and in the same
    traversal* (map nodes 0…N−1, intermediate nodes N…n_exist−1), which the transition calls near."""
    j = np.arange(n_exist)
    start = np.where(j < n_map, 0, n_map)
    end = np.where(j < n_map, min(n_map, n_exist), n_exist)
    return np.maximum(j - w_u, start), np.minimum(j + w_u + 1, end)


@dataclass(frozen=True)
class BeliefUpdate:
    """PBU: a belief over the nodes and one more state, "a place my map does not have" (new).

    Nodes are the map keyframes and, in the loop variant, the intermediate keyframes, each of which
    exists from the step it is seen on (the belief never spreads over keyframes still to come).
    Transition (a Markov chain, rows sum to one): a node keeps 1 − p_leave and spreads it with weight
    α over the 2·w_u + 1 slots around it in its own traversal (map, or intermediate stretch) and β
    over every other node; a slot with no node (past the end of the map, or ahead of the newest
    intermediate keyframe: the robot moving on into places it has not mapped) sends its share to
    new, and so does p_leave. New keeps 1 − p_return and gives p_return uniformly to every existing
    node (a re-localisation after an unmapped stretch: the only way the belief can jump far). Likelihood: a
    softmax of sharpness κ over the similarities, new scoring s_new (what an unmapped place is
    expected to reach). After each test keyframe the most probable state decides, when its posterior
    is ≥ η: a node is accepted if its similarity is above τ; new sets the localization to −1 ("not
    mapped"); otherwise the previous localization stands. The belief runs through the intermediate
    keyframes too, but only test keyframes decide.
    """

    alpha: float = 1.0
    beta: float = 1e-6
    w_u: int = 7
    kappa: float = 15.0
    eta: float = 0.3
    s_new: float = 0.22     # measured on the mapping model dinov2s-b7-vlad: docs/baselines.md "PBU's new-place state"
    p_leave: float = 0.01
    p_return: float = 0.1
    name: str = "pbu"
    score_range: tuple[float, float] = (0.0, 1.0)
    score_label: str = "similarity of the believed node"

    def predict(self, b: np.ndarray, n_map: int) -> np.ndarray:
        """One transition of the belief (existing nodes, then new as its last entry)."""
        nodes, new = b[:-1], b[-1]
        n = len(nodes)
        lo, hi = _segment_bounds(n_map, n, self.w_u)
        n_near = hi - lo
        slots = 2 * self.w_u + 1
        z = self.alpha * slots + self.beta * (n - n_near)  # each source node's total outgoing weight
        c = np.r_[0.0, np.cumsum(nodes / z)]
        near = c[hi] - c[lo]
        moved = self.alpha * near + self.beta * (c[-1] - near)
        off_map = self.alpha * (slots - n_near) / z        # neighbours not in the map: a new place
        out = np.empty_like(b)
        out[:-1] = (1 - self.p_leave) * moved + self.p_return * new / n
        out[-1] = np.sum(nodes * (self.p_leave + (1 - self.p_leave) * off_map)) + (1 - self.p_return) * new
        return out

    def _likelihood(self, q: np.ndarray) -> np.ndarray:
        """Softmax likelihood of the existing nodes' similarities `q` and of new (scoring s_new)."""
        s = np.r_[q, self.s_new]
        return np.exp(self.kappa * (s - s.max()))

    def beliefs(self, view: CaseView) -> Iterator[np.ndarray]:
        """The belief after each intermediate and test keyframe: over the nodes that exist by then
        (map, then intermediate keyframes up to the current one), with new as the last entry."""
        n_map, n_inter = view.n_map, view.n_inter
        n0 = n_map + (1 if n_inter else 0)
        b = np.full(n0 + 1, 1.0 / (n0 + 1))
        for row, q in enumerate(view.sim):
            n_exist = n_map + min(row + 1, n_inter)
            if len(b) - 1 < n_exist:  # an intermediate keyframe joins the map: a node with no belief yet
                b = np.r_[b[:-1], np.zeros(n_exist - (len(b) - 1)), b[-1]]
            b = self.predict(b, n_map) * self._likelihood(q[:n_exist])
            b /= b.sum()
            yield b

    def _trace(self, view: CaseView) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Per test keyframe: the most probable state (−1 for new), its posterior, its similarity."""
        best, post, sim = [], [], []
        for row, b in enumerate(self.beliefs(view)):
            if row < view.n_inter:
                continue
            j = int(np.argmax(b))
            is_new = j == len(b) - 1
            best.append(-1 if is_new else j)
            post.append(b[j])
            sim.append(-np.inf if is_new else view.sim[row, j])
        return np.array(best, np.int64), np.array(post), np.array(sim)

    def run(self, view: CaseView, taus: np.ndarray) -> MapperOutput:  # noqa: D102
        best, post, sim = self._trace(view)
        sure = post >= self.eta
        decide = sure[None, :] & ((best < 0)[None, :] | (sim[None, :] > taus[:, None]))
        per_frame = hold_last(decide, best)
        return MapperOutput(per_frame[:, -1], per_frame)
