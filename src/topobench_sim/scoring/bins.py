"""Bins of measured ambiguity: revisit cases by their ratio r = S⁻/S⁺, A.O. cases by their
distractor score S⁻ (DESIGN §3), with edges from the type definitions (α and τ_a), and the
successes k out of n cases in each bin — or, instead of ambiguity, by one of a case's difficulty
factors (docs/protocol.md, "Why is a case hard?"), revisits and A.O. cases still apart. Pure: numpy only."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from topobench_sim.records import AMBIGUITY, CASE_TYPES, FACTORS, NOVEL_TYPES, NUMERIC_FACTORS, Case, MeasureParams

REVISIT, NOVEL = "r", "S⁻"   # the measure that places a case in a bin (and the group: revisits, A.O.)
GROUP_NAMES = {REVISIT: "revisits", NOVEL: "A.O."}


@dataclass(frozen=True)
class Edges:
    """Ascending bin edges for revisits (`r`) and for A.O. cases (`s`): of r and S⁻ when `by` is
    AMBIGUITY, else of the numeric factor `by` for both. Every bin is [low, high) but the last, which
    is [low, high]; a case outside every bin is in none."""

    r: tuple[float, ...]
    s: tuple[float, ...]
    by: str = AMBIGUITY

    def __post_init__(self) -> None:
        for name, e in (("r", self.r), ("s", self.s)):
            if len(e) < 2 or any(not b > a for a, b in zip(e, e[1:])) or any(np.isnan(e)):
                raise ValueError(f"{name} edges must be at least two ascending numbers, got {list(e)}")

    def of(self, measure: str) -> tuple[float, ...]:
        """The edges of one measure (REVISIT or NOVEL)."""
        return self.r if measure == REVISIT else self.s

    def name(self, group: str) -> str:
        """What bins a group (REVISIT or NOVEL): 'r' or 'S⁻', or e.g. 'aliased_extent of revisits'."""
        return group if self.by == AMBIGUITY else f"{self.by} of {GROUP_NAMES[group]}"


def default_edges(measure: MeasureParams = MeasureParams()) -> Edges:
    """r: 0, 0.5, 0.7, α, 1, 1.25, ∞ (A+P from α on, P.O. below it; r > 1 when a look-alike beats the
    true place); S⁻: τ_a, 0.5, 0.65, 0.8, 1 (A.O. from τ_a on)."""
    r = sorted({0.0, 0.5, 0.7, measure.alpha, 1.0, 1.25, np.inf})
    s = sorted({measure.tau_a, *(x for x in (0.5, 0.65, 0.8) if x > measure.tau_a), 1.0})
    return Edges(tuple(float(x) for x in r), tuple(float(x) for x in s))


def given_edges(r: Sequence[float] | None, s: Sequence[float] | None, by: str = AMBIGUITY,
                edges: Sequence[float] | None = None) -> Edges | None:
    """Edges from what a user gave — for ambiguity, r and S⁻ edges (either may be left to the defaults);
    for a factor, its edges for both groups — or None for none given."""
    if by != AMBIGUITY:
        if edges is None:
            return None
        e = tuple(float(x) for x in edges)
        return Edges(e, e, by)
    if r is None and s is None:
        return None
    d = default_edges()
    return Edges(tuple(float(x) for x in (r if r is not None else d.r)), tuple(float(x) for x in (s if s is not None else d.s)))


def factor_edges(by: str, measure: MeasureParams = MeasureParams()) -> Edges:
    """Default edges of a numeric factor, for both groups. aliased_extent: 0, 1, 2, 3, 5, L − L_a + 1
    (0 is P.O.; the last bin closed at the most there can be); lateral_m: 0, 0.1, 0.25, 0.5, 1, and the
    ground-truth radius 1.5 m; yaw_deg: 0, 5, 15, 30, 60, and the ground-truth heading limit 90°;
    spacing_ratio: 0, 0.8, 0.95, 1.05, 1.25, ∞ (1 = the same keyframe spacing as the map)."""
    top = measure.L - measure.la + 1
    edges = {"aliased_extent": sorted({*(e for e in (0, 1, 2, 3, 5) if e < top), max(top, 1)}),
             "lateral_m": sorted({*(e for e in (0.0, 0.1, 0.25, 0.5, 1.0) if e < measure.gt_radius), measure.gt_radius}),
             "yaw_deg": sorted({*(e for e in (0.0, 5.0, 15.0, 30.0, 60.0) if e < measure.gt_heading_deg),
                                measure.gt_heading_deg}),
             "spacing_ratio": [0.0, 0.8, 0.95, 1.05, 1.25, np.inf]}
    if by not in edges:
        raise ValueError(f"unknown factor {by!r}; bin by one of {', '.join(NUMERIC_FACTORS)}")
    e = tuple(float(x) for x in edges[by])
    return Edges(e, e, by)


def binning_edges(by: str = AMBIGUITY, measure: MeasureParams = MeasureParams()) -> Edges:
    """The default edges for binning by ambiguity (`default_edges`) or by a numeric factor (`factor_edges`)."""
    return default_edges(measure) if by == AMBIGUITY else factor_edges(by, measure)


def factor_value(case: Case, by: str) -> float:
    """A case's value of a numeric factor (NaN where it has none: no factors stored, or no viewpoint gap)."""
    f = case.factors
    if by not in NUMERIC_FACTORS:
        raise ValueError(f"unknown factor {by!r}; use one of {', '.join(NUMERIC_FACTORS)}")
    if f is None:
        return float("nan")
    if by in ("lateral_m", "yaw_deg"):
        return float("nan") if f.viewpoint_gap is None else float(getattr(f.viewpoint_gap, by))
    value = getattr(f, by)
    return float("nan") if value is None else float(value)


def case_value(case: Case, by: str = AMBIGUITY) -> float:
    """What bins a case: r (revisits) or S⁻ (A.O.) for AMBIGUITY, else the factor's value; NaN where undefined."""
    if by != AMBIGUITY:
        return factor_value(case, by)
    value = case.ratio if case.is_revisit else case.s_minus
    return float("nan") if value is None else float(value)


def condition_label(case: Case) -> str | None:
    """'day → dusk': a case's condition pair (map, test), or None without factors."""
    return None if case.factors is None else " → ".join(case.factors.condition_pair)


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


@dataclass(frozen=True)
class FactorBin:
    """The cases of one group (REVISIT or NOVEL) in one bin of one factor, and how many succeeded."""

    factor: str
    group: str
    label: str   # '[0, 1)', or a condition pair 'day → dusk'
    k: int
    n: int


def factor_bins(cases: Sequence[Case], success: np.ndarray, measure: MeasureParams = MeasureParams(),
                factors: Sequence[str] = FACTORS) -> list[FactorBin]:
    """Per factor, revisits then A.O. cases: the successes k of n cases in every bin that holds one —
    numeric factors in their default edges (`factor_edges`), condition pairs one bin each (sorted).
    A case without the factor (no factors stored; no viewpoint gap) is in no bin of it."""
    ok = np.asarray(success, dtype=bool)
    revisit = np.array([c.is_revisit for c in cases], dtype=bool)
    out = []
    for factor in factors:
        for group, member in ((REVISIT, revisit), (NOVEL, ~revisit)):
            if factor == "condition_pair":
                labels = [condition_label(c) if m else None for c, m in zip(cases, member)]
                for lab in sorted({x for x in labels if x is not None}):
                    hit = np.array([x == lab for x in labels], dtype=bool)
                    out.append(FactorBin(factor, group, lab, int(np.sum(hit & ok)), int(np.sum(hit))))
                continue
            e = factor_edges(factor, measure).of(group)
            values = np.array([factor_value(c, factor) for c in cases], dtype=float)
            k, n = binned_counts(values[member], ok[member], e)
            out += [FactorBin(factor, group, bin_label(e[i], e[i + 1], i == len(e) - 2), int(k[i]), int(n[i]))
                    for i in range(len(n)) if n[i]]
    return out
