"""Per-type rates, their Jeffreys 95% intervals, and Balanced Localization Accuracy (BLA)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.special import betaincinv

from topobench_sim.records import CASE_TYPES

CI_LEVEL = 0.95


def jeffreys_interval(k: np.ndarray | int, n: np.ndarray | int, level: float = CI_LEVEL) -> tuple[np.ndarray, np.ndarray]:
    """Equal-tailed Jeffreys interval: quantiles of Beta(k + 1/2, n − k + 1/2); NaN where n = 0.

    At k = 0 the lower bound is 0 and at k = n the upper bound is 1 (Brown, Cai & DasGupta,
    2001), so the interval always contains the observed rate.
    """
    k = np.asarray(k, dtype=float)
    n = np.asarray(n, dtype=float)
    a, b = k + 0.5, n - k + 0.5
    tail = (1.0 - level) / 2.0
    lo = np.where(n > 0, np.where(k > 0, betaincinv(a, b, tail), 0.0), np.nan)
    hi = np.where(n > 0, np.where(k < n, betaincinv(a, b, 1.0 - tail), 1.0), np.nan)
    return lo, hi


def smoothed_rate(k: np.ndarray | int, n: np.ndarray | int) -> np.ndarray:
    """Jeffreys-smoothed success rate (k + 1/2) / (n + 1), the factor BLA multiplies."""
    return (np.asarray(k, dtype=float) + 0.5) / (np.asarray(n, dtype=float) + 1.0)


def bla(k: np.ndarray, n: np.ndarray) -> np.ndarray:
    """BLA per row: geometric mean over the three types of the smoothed rates; NaN if a type has no cases.

    `k` has shape (..., 3) in CASE_TYPES order and `n` shape (3,) or broadcastable to it.
    """
    k = np.asarray(k, dtype=float)
    n = np.broadcast_to(np.asarray(n, dtype=float), k.shape)
    value = np.exp(np.mean(np.log(smoothed_rate(k, n)), axis=-1))
    return np.where(np.all(n > 0, axis=-1), value, np.nan)


@dataclass(frozen=True)
class Rate:
    """k successes out of n cases of one type."""

    k: int
    n: int

    @property
    def rate(self) -> float | None:
        """The raw accuracy k/n, or None with no cases."""
        return self.k / self.n if self.n else None

    @property
    def ci(self) -> tuple[float, float] | None:
        """The 95% Jeffreys interval, or None with no cases."""
        if not self.n:
            return None
        lo, hi = jeffreys_interval(self.k, self.n)
        return float(lo), float(hi)

    def to_json(self) -> dict:
        """{"k", "n", "rate", "ci"} with nulls where there are no cases."""
        ci = self.ci
        return {"k": self.k, "n": self.n, "rate": self.rate, "ci": list(ci) if ci else None}


@dataclass(frozen=True)
class Figures:
    """Accuracy per case type and BLA for one set of cases at one threshold."""

    rates: dict[str, Rate]
    bla: float | None
    bla_reason: str | None

    def to_json(self) -> dict:
        """{"types": {type: Rate}, "bla": number or null, "bla_reason": why null, or null}."""
        return {"types": {t: r.to_json() for t, r in self.rates.items()},
                "bla": self.bla, "bla_reason": self.bla_reason}


def figures(k: np.ndarray | list[int], n: np.ndarray | list[int]) -> Figures:
    """Figures from per-type counts in CASE_TYPES order."""
    k = [int(x) for x in k]
    n = [int(x) for x in n]
    rates = {t: Rate(k[i], n[i]) for i, t in enumerate(CASE_TYPES)}
    missing = [t for t in CASE_TYPES if rates[t].n == 0]
    if missing:
        return Figures(rates, None, f"no {', '.join(missing)} cases: BLA needs all three types")
    return Figures(rates, float(bla(np.array(k), np.array(n))), None)
