"""From outcomes (success per case and threshold) to the figures a run reports, in one pass over all τ."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from topobench_sim.records import CASE_TYPES, ROLES
from topobench_sim.scoring.outcomes import Outcomes
from topobench_sim.scoring.operating_points import OperatingPoint, choose_ao_index, choose_bla_max_index
from topobench_sim.scoring.rates import Figures, bla, figures

AO_LEVELS: tuple[float, ...] = (0.90, 0.99)
OPERATING_POINTS: tuple[str, ...] = tuple(f"ao@{rho:.2f}" for rho in AO_LEVELS) + ("bla_max",)
_AO = CASE_TYPES.index("A.O.")


def type_counts(types: np.ndarray, success: np.ndarray, mask: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Successes per threshold and type (shape (taus, 3)) and cases per type (shape (3,)), for the masked cases."""
    onehot = np.asarray(types)[:, None] == np.arange(len(CASE_TYPES))[None, :]
    if mask is not None:
        onehot &= np.asarray(mask, dtype=bool)[:, None]
    onehot = onehot.astype(np.int64)
    return np.asarray(success, dtype=np.int64).T @ onehot, onehot.sum(axis=0)


@dataclass(frozen=True)
class SweepRow:
    """Validation and test figures at one threshold."""

    tau: float
    val: Figures
    test: Figures

    def to_json(self) -> dict:
        """{"tau", "val", "test"}."""
        return {"tau": self.tau, "val": self.val.to_json(), "test": self.test.to_json()}


@dataclass(frozen=True)
class ScoreSummary:
    """What `score` reports: the headline figures, the sweep and the operating points.

    The headline is over all cases when the outcomes have no thresholds, else the test
    figures at BLA_max (`headline_source` says which).
    """

    headline: Figures | None
    headline_source: str
    sweep: tuple[SweepRow, ...]
    operating_points: dict[str, OperatingPoint]

    def to_json(self) -> dict:
        """The JSON object documented in docs/score-json.md."""
        return {"types": self.headline.to_json()["types"] if self.headline else None,
                "bla": self.headline.bla if self.headline else None,
                "bla_reason": self.headline.bla_reason if self.headline else None,
                "headline": self.headline_source,
                "sweep": [r.to_json() for r in self.sweep],
                "operating_points": {k: op.to_json() for k, op in self.operating_points.items()}}

    @classmethod
    def from_json(cls, doc: dict) -> "ScoreSummary":
        """The summary `to_json` wrote (figures are rebuilt from their counts)."""
        def fig(d: dict | None) -> Figures | None:
            if d is None:
                return None
            return figures([d["types"][t]["k"] for t in CASE_TYPES], [d["types"][t]["n"] for t in CASE_TYPES])

        sweep = tuple(SweepRow(r["tau"], fig(r["val"]), fig(r["test"])) for r in doc.get("sweep", ()))
        ops = {k: OperatingPoint(k, v["tau"], v["in_tolerance"], fig(v["val"]), fig(v["test"]), v["note"])
               for k, v in doc.get("operating_points", {}).items()}
        headline = ops["bla_max"].test if "bla_max" in ops else (fig(doc) if doc.get("types") else None)
        return cls(headline, doc.get("headline", ""), sweep, ops)


def _l_ao(k: np.ndarray, n: np.ndarray) -> np.ndarray:
    if n[_AO] == 0:
        return np.full(k.shape[0], np.nan)
    return k[:, _AO] / n[_AO]


def summarise(outcomes: Outcomes) -> ScoreSummary:
    """Per-type figures and BLA; with thresholds and roles, the sweep and the three operating points."""
    if outcomes.taus is None:
        k, n = type_counts(outcomes.types, outcomes.success)
        return ScoreSummary(figures(k[0], n), "all cases", (), {})
    if outcomes.roles is None:
        raise ValueError("a threshold sweep needs validation and test roles to choose operating points")
    is_val = outcomes.roles == ROLES.index("val")
    kv, nv = type_counts(outcomes.types, outcomes.success, is_val)
    kt, nt = type_counts(outcomes.types, outcomes.success, ~is_val)
    taus = np.asarray(outcomes.taus, dtype=float)
    sweep = tuple(SweepRow(float(t), figures(kv[i], nv), figures(kt[i], nt)) for i, t in enumerate(taus))

    def at(name: str, idx: int | None, in_tol: bool | None, note: str | None) -> OperatingPoint:
        if idx is None:
            return OperatingPoint(name, None, in_tol, None, None, note)
        return OperatingPoint(name, float(taus[idx]), in_tol, sweep[idx].val, sweep[idx].test, note)

    ops: dict[str, OperatingPoint] = {}
    l_ao = _l_ao(kv, nv)
    for rho in AO_LEVELS:
        name = f"ao@{rho:.2f}"
        ops[name] = at(name, *choose_ao_index(l_ao, rho))
    idx, note = choose_bla_max_index(bla(kv, nv))
    ops["bla_max"] = at("bla_max", idx, None, note)
    headline = ops["bla_max"].test
    return ScoreSummary(headline, "test cases at bla_max", sweep, ops)
