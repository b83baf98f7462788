"""The Mapper protocol (DESIGN §4) and what a mapper sees of a case.

A mapper is given the map keyframes, then (loop variant) the intermediate keyframes, which join
the map as indices N…N+I−1, then the test keyframes; it answers, for every threshold of a grid,
the map index it localizes the last test keyframe at, or −1. The whole grid in one pass.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Protocol, runtime_checkable

import numpy as np

from topobench_sim.records import Case, SplitParams


@dataclass(frozen=True)
class CaseView:
    """One case as a mapper sees it. The stream is map (N), intermediate (I), test (L) keyframes in order.

    `sim[k, j]`: similarity of stream keyframe N + k (intermediate or test) to node j < N + I, under
    the split's reference model. `desc`: the stream's descriptors; `poses`: (x, y, yaw) per stream
    keyframe; `odometry`: noisy (dx, dy, dyaw) from the previous keyframe of the same traversal
    (zero at each traversal start); `image(k)` loads stream keyframe k's RGB image on demand.
    """

    case: Case
    params: SplitParams
    n_map: int
    n_inter: int
    n_test: int
    desc: np.ndarray
    sim: np.ndarray
    poses: np.ndarray
    s: np.ndarray
    odometry: np.ndarray
    image_paths: tuple[Path, ...]
    training: tuple[Path, ...] = ()
    image_loader: Callable[[Path], np.ndarray] | None = field(default=None, compare=False)

    @property
    def n_prior(self) -> int:
        """Nodes a decision can name: map plus intermediate keyframes."""
        return self.n_map + self.n_inter

    @property
    def test_sim(self) -> np.ndarray:
        """L × (N + I) similarity of the test keyframes to the nodes."""
        return self.sim[self.n_inter:]

    def image(self, k: int) -> np.ndarray:
        """RGB image of stream keyframe k."""
        from topobench_sim.vpr.images import load_rgb

        return (self.image_loader or load_rgb)(self.image_paths[k])


@dataclass
class MapperOutput:
    """Per threshold: the decision after the last test keyframe (`pred`, shape (T,)), the localization
    after each test keyframe (`per_frame`, (T, L)), and optionally the graph per threshold."""

    pred: np.ndarray
    per_frame: np.ndarray
    graphs: list[tuple[np.ndarray, np.ndarray]] | None = None  # per τ: (node stream indices, edges (E, 2))


@runtime_checkable
class Mapper(Protocol):
    """A mapper under test: a name, a score range for the default τ grid, and one-pass `run`."""

    name: str
    score_range: tuple[float, float]

    def run(self, view: CaseView, taus: np.ndarray) -> MapperOutput:
        """Answer every threshold of `taus` for one case."""
        ...


def default_taus(mapper: Mapper, n: int = 101) -> np.ndarray:
    """The default grid: n evenly spaced thresholds over the mapper's declared score range."""
    lo, hi = mapper.score_range
    return np.round(np.linspace(lo, hi, n), 10)


def hold_last(accept: np.ndarray, choice: np.ndarray) -> np.ndarray:
    """Localization after each step for every threshold: the latest accepted choice, −1 before any.

    `accept` (T, L) bool and `choice` (T, L) or (L,) int → (T, L).
    """
    accept = np.asarray(accept, bool)
    choice = np.broadcast_to(np.asarray(choice), accept.shape)
    idx = np.where(accept, np.arange(accept.shape[1])[None, :], -1)
    last = np.maximum.accumulate(idx, axis=1)
    out = np.take_along_axis(choice, np.maximum(last, 0), axis=1)
    return np.where(last >= 0, out, -1)


def chain_graph_for(n: int, i: int, per_frame_row: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The graph a keyframe mapper builds over n map and i intermediate keyframes: each linked in
    order, plus an edge each time its localization moves from one node to another (a loop closure)."""
    edges = [(k, k + 1) for k in range(n - 1)] + [(n + k, n + k + 1) for k in range(i - 1)]
    prev = n + i - 1 if i else -1
    for j in per_frame_row:
        if j >= 0 and prev >= 0 and j != prev:
            edges.append((int(prev), int(j)))
        if j >= 0:
            prev = int(j)
    return np.arange(n + i), np.array(edges, dtype=np.int64).reshape(-1, 2)
