"""The Mapper protocol (DESIGN §4) and what a mapper sees of a case.

A mapper is given the map keyframes, then (loop variant) the intermediate keyframes, which join
the map as indices N…N+I−1, then the test keyframes; it answers, for every threshold of a grid,
the map index it localizes the last test keyframe at, or −1. The whole grid in one pass.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field
from typing import Callable, Protocol, runtime_checkable

import numpy as np

from topobench_sim.records import SplitParams


class ImageSource:
    """Images by stream index, loaded on demand. It holds no paths a mapper could follow into the split:
    `load` is a bound loader (a number into the split reader's own table)."""

    __slots__ = ("_load", "_n", "__weakref__")

    def __init__(self, load: Callable[[int], np.ndarray], n: int) -> None:
        self._load, self._n = load, n

    def __len__(self) -> int:
        return self._n

    def __call__(self, k: int) -> np.ndarray:
        if not 0 <= k < self._n:
            raise IndexError(f"image {k} of {self._n}")
        return self._load(k)

    def __copy__(self) -> "ImageSource":
        return self  # immutable; a copy must not outlive the images it names

    def __deepcopy__(self, memo: dict) -> "ImageSource":
        return self

    def __reduce__(self):
        raise TypeError("images load only in the process that read the split: load them there "
                        "(view.image(k)) and send the arrays")


@dataclass(frozen=True)
class CaseView:
    """One case as a mapper sees it (DESIGN §3): the stream of map (N), intermediate (I) and test (L)
    keyframes, as descriptors, similarities, images and odometry, and the split's parameters — never
    ground truth, case type, route distances, the distractor or any pose.

    `sim[k, j]`: similarity of stream keyframe N + k (intermediate or test) to node j < N + I, under the
    mapping model. `desc`: the stream's descriptors. `odometry`: per stream keyframe the noisy motion
    (dx, dy, dyaw, robot frame) from the previous keyframe of the same traversal under the split's noise
    model — zero at the map's start and wherever the stream changes traversal (the intermediate's start,
    or the test's start in the kidnapped variant), continuous from the intermediate stretch into the
    test. `image_keys`: the sha256 of each keyframe's image, for caches keyed by content. `image(k)`
    loads stream keyframe k's RGB image.
    """

    params: SplitParams
    n_map: int
    n_inter: int
    n_test: int
    desc: np.ndarray
    sim: np.ndarray
    odometry: np.ndarray
    image_keys: tuple[str, ...]
    images: ImageSource = field(compare=False, repr=False)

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
        return self.images(k)

    def map_key(self) -> str:
        """A digest of what the map phase depends on (the map's images and odometry): a stateful
        mapper may reuse its map phase for every case whose key is equal."""
        h = hashlib.sha256("\n".join(self.image_keys[: self.n_map]).encode())
        h.update(np.ascontiguousarray(self.odometry[: self.n_map], dtype=np.float64).tobytes())
        return h.hexdigest()


@dataclass(frozen=True)
class TrainingData:
    """Images of traversals that are never evaluated (the split's training worlds), for mappers that
    learn from appearance (FAB-MAP's vocabulary and Chow-Liu tree); `keys` are their sha256 digests."""

    keys: tuple[str, ...]
    images: ImageSource = field(compare=False, repr=False)

    def digest(self) -> str:
        """What a model trained on these images depends on."""
        return hashlib.sha256("\n".join(self.keys).encode()).hexdigest()


@dataclass
class MapperOutput:
    """Per threshold: the decision after the last test keyframe (`pred`, shape (T,)), the localization
    after each test keyframe (`per_frame`, (T, L)), and optionally the graph per threshold."""

    pred: np.ndarray
    per_frame: np.ndarray
    graphs: list[tuple[np.ndarray, np.ndarray]] | None = None  # per τ: (node stream indices, edges (E, 2))


@runtime_checkable
class Mapper(Protocol):
    """A mapper under test: a name, the range of its score for the default τ grid, and one-pass `run`.

    The score is oriented so that a larger τ never accepts more (DESIGN §3): a mapper whose natural
    score is an error negates it, and says so in an optional `score_label` (e.g. "−template error").
    Mappers that learn from images may also define `fit(training: TrainingData | None) -> Mapper`,
    called once per split before any case (None: the split has no training traversals).
    """

    name: str
    score_range: tuple[float, float]

    def run(self, view: CaseView, taus: np.ndarray) -> MapperOutput:
        """Answer every threshold of `taus` for one case."""
        ...


def score_label(mapper: Mapper) -> str:
    """What a mapper's τ thresholds (its optional `score_label`, else "score"): the curves' axis."""
    return str(getattr(mapper, "score_label", "score"))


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
