"""Turning traversals into cases (DESIGN §3): ground truth from poses, keyframing by similarity,
overlap, and A.O. cases made by deleting the overlap and a halo from the map. Pure: arrays in, records out."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from topobench_sim.ambiguity.classify import CaseMeasure, classify_case


def ground_truth(test_xy: np.ndarray, test_yaw: np.ndarray, map_xy: np.ndarray, map_yaw: np.ndarray,
                 radius: float = 1.5, heading_deg: float = 90.0, sim: np.ndarray | None = None,
                 t2: float | None = None) -> list[tuple[int, ...]]:
    """Per test keyframe, the map keyframes within `radius` metres and `heading_deg` of heading
    (and, for mining real data, with similarity ≥ t2: the place must also be visibly shared)."""
    d = np.linalg.norm(np.asarray(test_xy)[:, None, :2] - np.asarray(map_xy)[None, :, :2], axis=2)
    dh = np.abs(np.angle(np.exp(1j * (np.asarray(test_yaw)[:, None] - np.asarray(map_yaw)[None, :]))))
    ok = (d <= radius) & (dh <= np.radians(heading_deg) + 1e-12)
    if sim is not None and t2 is not None:
        ok &= np.asarray(sim) >= t2
    return [tuple(int(j) for j in np.flatnonzero(row)) for row in ok]


def keyframes_by_similarity(desc: np.ndarray, threshold: float = 0.8) -> np.ndarray:
    """Rows kept as keyframes: the first, then each whose similarity to the last kept one is ≤ threshold."""
    desc = np.asarray(desc)
    if len(desc) == 0:
        return np.zeros(0, dtype=np.int64)
    kept = [0]
    for i in range(1, len(desc)):
        if float(desc[i] @ desc[kept[-1]]) <= threshold:
            kept.append(i)
    return np.array(kept, dtype=np.int64)


@dataclass(frozen=True)
class Candidate:
    """A measured test window: the rows it uses and what classify_case found."""

    map_rows: tuple[int, ...]
    intermediate_rows: tuple[int, ...]
    test_rows: tuple[int, ...]
    gt: tuple[tuple[int, ...], ...]
    route_to_gt: tuple[float, ...]
    measure: CaseMeasure


def measure_window(sim_prior: np.ndarray, gt: list[tuple[int, ...]], route: np.ndarray, map_rows, inter_rows,
                   test_rows, *, alpha: float, tau_a: float, la: int, halo: float) -> Candidate:
    """Classify one window given its L×(N+I) similarity, ground truth and (N+I)² route distances."""
    m = classify_case(sim_prior, gt, route, alpha=alpha, tau_a=tau_a, la=la, halo=halo)
    r2g = np.min(route[:, list(gt[-1])], axis=1) if gt[-1] else np.zeros(0)
    return Candidate(tuple(int(i) for i in map_rows), tuple(int(i) for i in inter_rows), tuple(int(i) for i in test_rows),
                     tuple(gt), tuple(float(x) for x in r2g), m)


def travel_route(s: np.ndarray, xy: np.ndarray, segment: np.ndarray) -> np.ndarray:
    """Route distance for real data: |Δs| between keyframes of one traversal (the paper's rule), the
    straight-line distance (a lower bound) between keyframes of different traversals (`segment` ids)."""
    s, xy, segment = np.asarray(s, float), np.asarray(xy, float)[:, :2], np.asarray(segment)
    along = np.abs(s[:, None] - s[None, :])
    across = np.linalg.norm(xy[:, None] - xy[None], axis=2)
    return np.where(segment[:, None] == segment[None, :], along, across)


def delete_overlap(map_rows: np.ndarray, gt: list[tuple[int, ...]], route: np.ndarray, halo: float) -> np.ndarray:
    """Map indices that survive deleting every ground-truth member of the window and all within `halo` of one."""
    members = sorted({j for g in gt for j in g})
    if not members:
        return np.arange(len(map_rows))
    near = np.min(np.asarray(route)[:, members], axis=1) <= halo
    return np.flatnonzero(~near)
