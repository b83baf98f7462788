"""Bins of measured ambiguity: revisit cases by their ratio r = S⁻/S⁺, A.O. cases by their
distractor score S⁻ (DESIGN §3), with edges from the type definitions (α and τ_a), and the
successes k out of n cases in each bin. Pure: numpy only."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from topobench_sim.records import CASE_TYPES, NOVEL_TYPES, MeasureParams

REVISIT, NOVEL = "r", "S⁻"   # the measure that places a case in a bin


@dataclass(frozen=True)
class Edges:
    """Ascending bin edges for revisits (by r) and for A.O. cases (by S⁻). Every bin is [low, high)
    but the last, which is [low, high]; a case outside every bin is in none."""

    r: tuple[float, ...]
    s: tuple[float, ...]

    def __post_init__(self) -> None:
        for name, e in (("r", self.r), ("s", self.s)):
            if len(e) < 2 or any(not b > a for a, b in zip(e, e[1:])) or any(np.isnan(e)):
                raise ValueError(f"{name} edges must be at least two ascending numbers, got {list(e)}")

    def of(self, measure: str) -> tuple[float, ...]:
        """The edges of one measure (REVISIT or NOVEL)."""
        return self.r if measure == REVISIT else self.s


def default_edges(measure: MeasureParams = MeasureParams()) -> Edges:
    """r: 0, 0.5, 0.7, α, 1, 1.25, ∞ (A+P from α on, P.O. below it; r > 1 when a look-alike beats the
    true place); S⁻: τ_a, 0.5, 0.65, 0.8, 1 (A.O. from τ_a on)."""
    r = sorted({0.0, 0.5, 0.7, measure.alpha, 1.0, 1.25, np.inf})
    s = sorted({measure.tau_a, *(x for x in (0.5, 0.65, 0.8) if x > measure.tau_a), 1.0})
    return Edges(tuple(float(x) for x in r), tuple(float(x) for x in s))


def given_edges(r: Sequence[float] | None, s: Sequence[float] | None) -> Edges | None:
    """Edges from what a user gave (either measure may be left to the defaults), or None for none given."""
    if r is None and s is None:
        return None
    d = default_edges()
    return Edges(tuple(float(x) for x in (r if r is not None else d.r)), tuple(float(x) for x in (s if s is not None else d.s)))


def case_measure(types: np.ndarray) -> np.ndarray:
    """Per case (type indices into CASE_TYPES), the measure that bins it: REVISIT or NOVEL."""
    novel = np.array([t in NOVEL_TYPES for t in CASE_TYPES])
    return np.where(novel[np.asarray(types, dtype=np.int64)], NOVEL, REVISIT)


def bin_index(values: np.ndarray, edges: Sequence[float]) -> np.ndarray:
    """The bin of each value (−1 outside every bin, and for NaN)."""
    v = np.asarray(values, dtype=float)
    e = np.asarray(edges, dtype=float)
    idx = np.searchsorted(e, v, side="right") - 1
    idx = np.where(v == e[-1], len(e) - 2, idx)        # the last bin is closed
    inside = (idx >= 0) & (idx < len(e) - 1) & ~np.isnan(v)
    return np.where(inside, idx, -1)


def binned_counts(values: np.ndarray, success: np.ndarray, edges: Sequence[float]) -> tuple[np.ndarray, np.ndarray]:
    """(k, n) per bin: successes and cases whose value lies in it."""
    idx = bin_index(values, edges)
    ok = np.asarray(success, dtype=bool)
    bins = len(edges) - 1
    n = np.bincount(idx[idx >= 0], minlength=bins)
    k = np.bincount(idx[(idx >= 0) & ok], minlength=bins)
    return k.astype(np.int64), n.astype(np.int64)


def bin_label(lo: float, hi: float, last: bool) -> str:
    """'[0.5, 0.7)', '[1.25, ∞)', '[0.8, 1]'."""
    high = "∞" if np.isinf(hi) else f"{hi:g}"
    return f"[{lo:g}, {high}{']' if last and not np.isinf(hi) else ')'}"
