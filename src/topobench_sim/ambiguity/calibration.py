"""Calibration of a synthetic split to a reference split (typically mined from real traversals):
per case type, quantile bands of the reference's measured ambiguity (r for revisits, S⁻ for A.O.),
and case counts in the reference's proportions scaled to the wanted total. Pure: arrays in,
records out."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np

from topobench_sim.ambiguity.classify import at_precision
from topobench_sim.records import CASE_TYPES, NOVEL_TYPES, Case

DEFAULT_BANDS = 5


@dataclass(frozen=True)
class Stratum:
    """A band of one type's defining measure, [low, high) — [low, high] when `closed` (a type's last
    band) — and how many cases to keep in it."""

    type: str
    low: float
    high: float
    count: int
    closed: bool = False

    def holds(self, value: float | None) -> bool:
        """Whether a measured value lies in the band, compared at the precision cases store it, so that a
        window measured afresh falls in the band its stored twin in a reference would."""
        if value is None or math.isnan(value):
            return False
        value = at_precision(value)
        return self.low <= value < self.high or (self.closed and value == self.high)

    def to_json(self) -> dict:
        """{"type", "low", "high", "count", "closed"}."""
        return {"type": self.type, "low": self.low, "high": self.high, "count": self.count, "closed": self.closed}


def defining_value(case: Case) -> float | None:
    """The measure that places a case in its type's bands: S⁻ for A.O., r otherwise."""
    return case.s_minus if case.type in NOVEL_TYPES else case.ratio


def largest_remainder(weights: Sequence[float], total: int, at_least_one: bool = False) -> list[int]:
    """`total` split in proportion to `weights` (Hamilton's method: floors, then the largest remainders,
    ties to the first); with `at_least_one`, a positive weight left with none then takes one from the
    largest share (when the total allows)."""
    w = np.asarray(weights, dtype=float)
    out = np.zeros(len(w), dtype=np.int64)
    if total <= 0 or w.sum() <= 0:
        return out.tolist()
    share = w / w.sum() * total
    out += np.floor(share).astype(np.int64)
    left = total - int(out.sum())
    order = sorted(range(len(w)), key=lambda i: (-(share[i] - np.floor(share[i])), i))
    for i in order[:left]:
        out[i] += 1
    if at_least_one and total >= int((w > 0).sum()):
        for i in np.flatnonzero((w > 0) & (out == 0)):
            out[int(np.argmax(out))] -= 1
            out[i] = 1
    return out.tolist()


def quantile_bands(values: Sequence[float], bands: int = DEFAULT_BANDS) -> tuple[np.ndarray, np.ndarray]:
    """(edges, reference cases per band): edges at the 0, 1/bands, …, 1 quantiles of `values` (equal
    quantiles merged, so a band is never empty of width), bands [low, high) but the last closed."""
    v = np.sort(np.asarray(values, dtype=float))
    edges = np.unique(np.quantile(v, np.linspace(0.0, 1.0, bands + 1)))
    if len(edges) == 1:   # every value equal: one closed band of zero width
        return np.array([edges[0], edges[0]]), np.array([len(v)])
    idx = np.clip(np.searchsorted(edges, v, side="right") - 1, 0, len(edges) - 2)
    return edges, np.bincount(idx, minlength=len(edges) - 1)


def match_strata(reference: Sequence[Case], counts: Mapping[str, int], bands: int = DEFAULT_BANDS) -> tuple[Stratum, ...]:
    """Strata that reproduce the reference's difficulty profile at the scale of `counts` (a recipe's
    cases per type). Types the reference has share the recipe's total less the counts of the types it
    lacks, in the reference's proportions (at least one each); each of them is split into quantile
    bands of the reference's values, with counts in proportion to the reference cases in each band.
    A type the reference lacks gets no strata: it keeps the recipe's own count and band."""
    values = {t: [v for c in reference if c.type == t and (v := defining_value(c)) is not None] for t in CASE_TYPES}
    matched = [t for t in CASE_TYPES if values[t]]
    total = sum(counts.values()) - sum(counts[t] for t in CASE_TYPES if t not in matched)
    per_type = dict(zip(matched, largest_remainder([len(values[t]) for t in matched], total, at_least_one=True)))
    out = []
    for t in matched:
        edges, ref_counts = quantile_bands(values[t], bands)
        wanted = largest_remainder(ref_counts, per_type[t])
        for i, n in enumerate(wanted):
            out.append(Stratum(t, float(edges[i]), float(edges[i + 1]), int(n), closed=i == len(wanted) - 1))
    return tuple(out)


def recognition_profile(cases: Sequence[Case]) -> dict[str, list[float]]:
    """Per revisit type present, how recognisable its true places are: the minimum, quartiles and
    maximum of the cases' S⁺. `--match` reproduces r, not S⁺, so the generation report sets a matched
    split's profile beside its reference's: revisits recognised far more easily than the reference's
    choose thresholds that refuse the reference's own (docs/results.md, "Synthetic against real")."""
    out = {}
    for t in (t for t in CASE_TYPES if t not in NOVEL_TYPES):
        v = [c.s_plus for c in cases if c.type == t and c.s_plus is not None]
        if v:
            out[t] = [at_precision(float(q)) for q in np.quantile(np.asarray(v, dtype=float), [0, 0.25, 0.5, 0.75, 1])]
    return out


def stratum_of(strata: Sequence[Stratum], ctype: str, value: float | None) -> int | None:
    """Index of the stratum of this type that holds the value, or None."""
    return next((i for i, s in enumerate(strata) if s.type == ctype and s.holds(value)), None)


def band_fill(strata: Sequence[Stratum], cases: Sequence[Case]) -> list[dict]:
    """Per stratum: its band, the cases requested and the cases achieved (kept cases of its type in it)."""
    return [{**s.to_json(), "requested": s.count,
             "achieved": sum(c.type == s.type and s.holds(defining_value(c)) for c in cases)} for s in strata]


def unfilled_bands(fill: Sequence[dict]) -> list[str]:
    """One line per band that got fewer cases than requested (a band is never widened to fill it)."""
    out = []
    for b in fill:
        if b["achieved"] < b["requested"]:
            shut = "]" if b["closed"] else ")"
            out.append(f"{b['type']} band [{b['low']:.3f}, {b['high']:.3f}{shut}: {b['achieved']} of "
                       f"{b['requested']} cases (no more candidate window measured in it)")
    return out
