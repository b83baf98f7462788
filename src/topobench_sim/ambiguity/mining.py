"""Candidate windows of a test traversal against a map (DESIGN §3), for generation and mining alike:
keyframing by similarity, route distances for real data, every window of L test keyframes in each
variant judged by the window kernel, and A.O. windows derived from revisits by deleting the
overlap. Pure: arrays in, records out."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from topobench_sim.ambiguity.classify import at_precision, similarity
from topobench_sim.ambiguity.window import NOVEL, REVISIT, Poses, Verdict, judge_window, pairwise_distance
from topobench_sim.records import VARIANTS, MeasureParams

KEYFRAME_SIM = 0.8


def keyframes_by_similarity(desc: np.ndarray, threshold: float = KEYFRAME_SIM) -> np.ndarray:
    """Rows kept as keyframes: the first, then each whose similarity to the last kept one is ≤ threshold
    (compared at the stored precision, as every threshold is)."""
    desc = np.asarray(desc, dtype=np.float64)
    if len(desc) == 0:
        return np.zeros(0, dtype=np.int64)
    kept = [0]
    for i in range(1, len(desc)):
        if at_precision(desc[i] @ desc[kept[-1]]) <= threshold:
            kept.append(i)
    return np.array(kept, dtype=np.int64)


def travel_route(s: np.ndarray, xy: np.ndarray, segment: np.ndarray, z: np.ndarray | None = None) -> np.ndarray:
    """Route distance for real data: |Δs| between keyframes of one traversal (the paper's rule), the
    straight-line distance (a lower bound; 3D when the heights `z` are given) between keyframes of
    different traversals (`segment` ids)."""
    s, xy, segment = np.asarray(s, float), np.asarray(xy, float)[:, :2], np.asarray(segment)
    pts = xy if z is None else np.column_stack([xy, np.asarray(z, float).reshape(-1)])
    along = np.abs(s[:, None] - s[None, :])
    across = np.linalg.norm(pts[:, None] - pts[None], axis=2)
    return np.where(segment[:, None] == segment[None, :], along, across)


@dataclass(frozen=True)
class Track:
    """The keyframes of one traversal: their frame rows, poses, travelled distance and typing descriptors."""

    name: str
    rows: np.ndarray
    poses: Poses
    s: np.ndarray
    desc: np.ndarray

    def __len__(self) -> int:
        return len(self.rows)


@dataclass(frozen=True)
class WindowPlan:
    """Which windows to cut: every `stride` keyframes, in these variants, with up to `intermediate`
    keyframes before the test sequence in the loop variant."""

    stride: int = 2
    intermediate: int = 20
    variants: tuple[str, ...] = VARIANTS


@dataclass(frozen=True)
class Candidate:
    """One judged window: keyframe indices into the map and test tracks, the frame rows they are,
    and the kernel's verdict. `derived`: an A.O. window made from a revisit by deleting the overlap."""

    map: str
    test: str
    variant: str
    end: int                             # index of the last test keyframe in the test track
    map_keys: tuple[int, ...]
    inter_keys: tuple[int, ...]
    test_keys: tuple[int, ...]
    map_rows: tuple[int, ...]
    intermediate_rows: tuple[int, ...]
    test_rows: tuple[int, ...]
    verdict: Verdict
    derived: bool = False

    @property
    def type(self) -> str | None:
        """The case type, or None when the window is not a case."""
        return self.verdict.type

    @property
    def case_id(self) -> str:
        """`<test traversal>-<last test row>-<variant>`, with `-ao` for a derived A.O. window."""
        return f"{self.test}-{self.test_rows[-1]:05d}-{self.variant}{'-ao' if self.derived else ''}"


def _tuple(a) -> tuple[int, ...]:
    return tuple(int(x) for x in a)


def measure_windows(mapt: Track, test: Track, route: np.ndarray, params: MeasureParams,
                    plan: WindowPlan = WindowPlan()) -> list[Candidate]:
    """Judge every window of `params.L` test keyframes (every `plan.stride`) in each variant against
    the whole map. `route` is the route distance between all keyframes, map first then test, shape
    (N + T)²."""
    n, L = len(mapt), params.L
    sim_map = similarity(test.desc, mapt.desc)
    sim_self = similarity(test.desc, test.desc)
    prior_all = Poses.concat(mapt.poses, test.poses)
    map_keys, map_rows = _tuple(range(n)), _tuple(mapt.rows)  # one tuple shared by every candidate
    out = []
    for end in range(L - 1, len(test), plan.stride):
        keys = np.arange(end - L + 1, end + 1)
        for variant in plan.variants:
            inter = np.arange(max(0, keys[0] - plan.intermediate), keys[0]) if variant == "loop" else np.arange(0)
            if variant == "loop" and len(inter) == 0:
                continue
            prior = np.r_[np.arange(n), n + inter]
            sim = np.concatenate([sim_map[keys], sim_self[np.ix_(keys, inter)]], axis=1)
            verdict = judge_window(sim, test.poses.take(keys), prior_all.take(prior), n, params,
                                   route=route[np.ix_(prior, prior)])
            out.append(Candidate(mapt.name, test.name, variant, int(end), map_keys, _tuple(inter), _tuple(keys),
                                 map_rows, _tuple(test.rows[inter]), _tuple(test.rows[keys]), verdict))
    return out


def _longest_run(idx: np.ndarray) -> np.ndarray:
    """The longest run of consecutive integers in sorted `idx` (the first such run on a tie)."""
    if len(idx) == 0:
        return idx
    starts = np.r_[0, np.flatnonzero(np.diff(idx) != 1) + 1]
    ends = np.r_[starts[1:], len(idx)]
    k = int(np.argmax(ends - starts))
    return idx[starts[k]:ends[k]]


def derive_novel(cand: Candidate, mapt: Track, test: Track, params: MeasureParams) -> Candidate | None:
    """The A.O. window made from a revisit window by deleting from the map every mapping keyframe
    within the halo (straight line, 3D) of any of its test keyframes, judged again by the kernel (novel by
    construction; a case only when the remaining map aliases it, S⁻ ≥ τ_a); None when the window is
    no revisit or nothing of the map is left. The map kept is the longest contiguous piece of what is
    left: a map with a hole would show a mapper, by the odometry step across it, which cases were
    made this way."""
    if cand.verdict.kind != REVISIT:
        return None
    keys, inter = np.array(cand.test_keys), np.array(cand.inter_keys, dtype=np.intp)
    dist = pairwise_distance(mapt.poses.points, test.poses.points[keys])
    keep = _longest_run(np.flatnonzero(dist.min(axis=1) > params.halo))
    if len(keep) == 0:
        return None
    tdesc = test.desc[keys]
    sim = np.concatenate([similarity(tdesc, mapt.desc[keep]), similarity(tdesc, test.desc[inter])], axis=1)
    prior = Poses.concat(mapt.poses.take(keep), test.poses.take(inter))
    verdict = judge_window(sim, test.poses.take(keys), prior, len(keep), params)
    assert verdict.kind == NOVEL, "deleting the overlap leaves every test keyframe beyond the halo"
    return replace(cand, map_keys=_tuple(keep), map_rows=_tuple(mapt.rows[keep]), verdict=verdict, derived=True)
