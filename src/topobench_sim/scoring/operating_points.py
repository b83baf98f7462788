"""Operating points chosen on validation cases (DESIGN §3): L_A.O.@ρ and BLA_max."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from topobench_sim.scoring.rates import Figures

AO_TOLERANCE = 0.03
# Rates are ratios of small integers: compare them with a margin far below 1/n for any real n,
# so that e.g. 87/100 counts as within 0.03 of 0.90 despite binary rounding.
_EPS = 1e-9


def choose_ao_index(l_ao: np.ndarray, rho: float, tol: float = AO_TOLERANCE) -> tuple[int | None, bool | None, str | None]:
    """Index of the threshold for L_A.O.@ρ on ascending τ: (index, in_tolerance, note).

    Within |L_A.O. − ρ| ≤ tol, prefer L_A.O. ≥ ρ and take the one nearest ρ (the smallest
    L_A.O. above ρ, else the largest below), ties to the smallest τ. With none in tolerance,
    take the smallest τ with L_A.O. ≥ ρ, else the τ of the highest L_A.O.; both flagged.
    """
    l_ao = np.asarray(l_ao, dtype=float)
    if l_ao.size == 0 or np.all(np.isnan(l_ao)):
        return None, None, "no A.O. validation cases: L_A.O. is undefined"
    valid = ~np.isnan(l_ao)
    inside = valid & (np.abs(l_ao - rho) <= tol + _EPS)
    above = valid & (l_ao >= rho - _EPS)
    preferred = inside & above
    if preferred.any():
        cand = np.where(preferred, l_ao, np.inf)
        return int(np.flatnonzero(cand <= cand.min() + _EPS)[0]), True, None
    if inside.any():
        cand = np.where(inside, l_ao, -np.inf)
        return int(np.flatnonzero(cand >= cand.max() - _EPS)[0]), True, None
    if above.any():
        return int(np.flatnonzero(above)[0]), False, f"no threshold within {tol} of {rho}: took the smallest τ with L_A.O. ≥ {rho}"
    best = np.nanmax(l_ao)
    return (int(np.flatnonzero(valid & (l_ao >= best - _EPS))[0]), False,
            f"no threshold reaches L_A.O. ≥ {rho}: took the highest L_A.O. ({best:.3f})")


def choose_bla_max_index(bla_values: np.ndarray) -> tuple[int | None, str | None]:
    """Index of the threshold that maximises validation BLA on ascending τ (ties: smallest τ)."""
    bla_values = np.asarray(bla_values, dtype=float)
    if bla_values.size == 0 or np.all(np.isnan(bla_values)):
        return None, "validation BLA is undefined at every threshold (a case type has no validation cases)"
    best = np.nanmax(bla_values)
    return int(np.flatnonzero(bla_values >= best - 1e-12)[0]), None


@dataclass(frozen=True)
class OperatingPoint:
    """A threshold chosen on validation cases, with the figures it gives on validation and test cases."""

    name: str
    tau: float | None
    in_tolerance: bool | None
    val: Figures | None
    test: Figures | None
    note: str | None

    def to_json(self) -> dict:
        """{"tau", "in_tolerance", "val", "test", "note"} with nulls where undefined."""
        return {"tau": self.tau, "in_tolerance": self.in_tolerance,
                "val": self.val.to_json() if self.val else None,
                "test": self.test.to_json() if self.test else None, "note": self.note}
