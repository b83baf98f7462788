"""How far a split's numbers may move between hosts and still be the same benchmark, and which of a
window's decisions lie that close to a threshold ("fragile": another host's last bits could turn them).

The tolerance was chosen from a measurement (benchmarks/numeric_drift.py, docs/protocol.md): the
largest drift seen was 1.7e-6 in a similarity and 3.3e-12 in 1 − cos of a descriptor row (onnxruntime
with its graph optimisation off; an emulated CPU without FMA moved them by 9.8e-7 and 2.1e-12);
threads, batch size and emulated AVX2 kernels moved nothing.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

from topobench_sim.ambiguity.window import NOVEL, REVISIT, UNRECOGNISABLE, Verdict
from topobench_sim.records import MeasureParams


@dataclass(frozen=True)
class Tolerance:
    """`descriptor`: the largest 1 − cos of a descriptor row to its pinned row; `score`: the largest
    |Δ| of a similarity, S⁺ or S⁻; `ratio`: the largest |Δ r|."""

    descriptor: float = 1e-9
    score: float = 1e-5
    ratio: float = 1e-5


TOLERANCE = Tolerance()


def _near(value: float | None, threshold: float | None, tol: float) -> bool:
    return value is not None and threshold is not None and abs(value - threshold) <= tol


def fragile_thresholds(verdict: Verdict, params: MeasureParams,
                       bands: Mapping[str, tuple[float, float]] | None = None,
                       tol: Tolerance = TOLERANCE) -> tuple[str, ...]:
    """The thresholds a judged window's measured values lie within tolerance of: 'T2' (is the true
    place recognisable), 'α' (A+P or P.O.), 'τ_a' (an A.O. case or none), 'band' (an edge of a
    recipe's band other than those). Empty for a window no last-bit drift can change (decisions from
    poses alone: novelty, ground truth, partial overlap)."""
    out = []
    if verdict.kind == REVISIT or verdict.reason == UNRECOGNISABLE:
        if _near(verdict.recognition, params.t2, tol.score):
            out.append("T2")
    m = verdict.measure
    if m is None:
        return tuple(out)
    if verdict.kind == REVISIT and _near(m.ratio, params.alpha, tol.ratio):
        out.append("α")
    if verdict.kind == NOVEL and _near(m.s_minus, params.tau_a, tol.score):
        out.append("τ_a")
    if bands and m.type in bands:
        value, edge_tol = (m.s_minus, tol.score) if m.type == "A.O." else (m.ratio, tol.ratio)
        defined = params.tau_a if m.type == "A.O." else params.alpha
        if any(_near(value, edge, edge_tol) and edge != defined for edge in bands[m.type]):
            out.append("band")
    return tuple(out)
