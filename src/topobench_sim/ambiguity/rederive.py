"""Re-derive a stored case's measured ambiguity from its fields and the split's descriptors alone."""

from __future__ import annotations

from typing import Mapping

import numpy as np

from topobench_sim.ambiguity.classify import CaseMeasure, classify_case
from topobench_sim.records import Case, SplitParams


def case_similarity(case: Case, descriptors: Mapping[str, np.ndarray]) -> np.ndarray:
    """The L×(N+I) similarity of the case's test keyframes to its map followed by intermediate keyframes."""
    def rows(ref) -> np.ndarray:
        return descriptors[ref.traversal][np.asarray(ref.frames, dtype=np.intp)]

    prior = [rows(case.map), rows(case.intermediate)] if case.intermediate.frames else [rows(case.map)]
    return rows(case.test) @ np.concatenate(prior).T


def rederive(case: Case, descriptors: Mapping[str, np.ndarray], params: SplitParams) -> CaseMeasure:
    """classify_case on the stored case: similarity from descriptors, halo from route_to_gt."""
    sim = case_similarity(case, descriptors)
    r2g = np.asarray(case.route_to_gt) if case.route_to_gt else None
    return classify_case(sim, case.gt, None, alpha=params.alpha, tau_a=params.tau_a, la=params.la, halo=params.halo,
                         route_to_gt=r2g)
