"""Outcomes: whether each case succeeded at each threshold, the input of every figure."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from topobench_sim.records import CASE_TYPES, ROLES, Case
from topobench_sim.scoring.success import success_matrix


@dataclass(frozen=True)
class Outcomes:
    """Success of each case at each threshold.

    `types` holds indices into CASE_TYPES, `roles` indices into ROLES (or None when the
    outcomes carry no roles), `taus` the ascending thresholds (or None for a single
    decision per case), `success` a bool array of shape (cases, thresholds) (one column
    when `taus` is None).
    """

    case_ids: tuple[str, ...]
    types: np.ndarray
    roles: np.ndarray | None
    taus: np.ndarray | None
    success: np.ndarray

    def __post_init__(self) -> None:
        n = len(self.case_ids)
        if self.types.shape != (n,) or self.success.ndim != 2 or self.success.shape[0] != n:
            raise ValueError("case_ids, types and success disagree in length")
        if self.roles is not None and self.roles.shape != (n,):
            raise ValueError("roles disagree in length with case_ids")
        n_taus = 1 if self.taus is None else len(self.taus)
        if self.success.shape[1] != n_taus:
            raise ValueError("success has a column per threshold")
        if self.taus is not None and np.any(np.diff(self.taus) <= 0):
            raise ValueError("taus must be strictly ascending")


def outcomes_from_predictions(cases: tuple[Case, ...] | list[Case], taus: np.ndarray, pred: np.ndarray,
                              d: float | np.ndarray) -> Outcomes:
    """Score a (cases × taus) matrix of predicted map indices (or −1) against the cases' ground truth."""
    return Outcomes(case_ids=tuple(c.id for c in cases),
                    types=np.array([CASE_TYPES.index(c.type) for c in cases], dtype=np.int64),
                    roles=np.array([ROLES.index(c.role) for c in cases], dtype=np.int64),
                    taus=np.asarray(taus, dtype=float), success=success_matrix(pred, cases, d))
