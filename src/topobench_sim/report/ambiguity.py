"""Accuracy against measured ambiguity: does the ambiguity a split measured predict how hard a case is?
Per split, test cases in bins of r = S⁻/S⁺ (revisits) and of S⁻ (A.O.), each mapper's accuracy at its
BLA_max threshold with the bin's 95% Jeffreys interval — synthetic and real splits side by side."""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np

from topobench_sim.records import Case
from topobench_sim.report.plots import _pyplot, legend_below, save_figure, unique_entries
from topobench_sim.scoring.bins import binned_counts, default_edges
from topobench_sim.scoring.rates import jeffreys_interval
from topobench_sim.scoring.success import success_matrix


def binned_accuracy(values: np.ndarray, success: np.ndarray, edges: Sequence[float]) -> list[tuple]:
    """(low, high, k, n, rate, (ci low, ci high)) for every bin holding cases (scoring/bins.py)."""
    k, n = binned_counts(values, success, edges)
    lo, hi = jeffreys_interval(k, n)
    return [(edges[i], edges[i + 1], int(k[i]), int(n[i]), k[i] / n[i], (float(lo[i]), float(hi[i])))
            for i in range(len(n)) if n[i]]


def _series(cases: Sequence[Case], ok: np.ndarray):
    test = np.array([c.role == "test" for c in cases])
    rev = test & np.array([c.is_revisit and c.ratio is not None for c in cases])
    ao = test & np.array([not c.is_revisit for c in cases])
    r = np.array([c.ratio if c.ratio is not None else np.nan for c in cases], float)
    s = np.array([c.s_minus if c.s_minus is not None else np.nan for c in cases], float)
    edges = default_edges()
    return binned_accuracy(r[rev], ok[rev], edges.r), binned_accuracy(s[ao], ok[ao], edges.s)


def accuracy_vs_ambiguity(splits: dict[str, tuple[Sequence[Case], float]], decisions: dict[str, dict[str, int]],
                          path: Path, formats=("png",)) -> list[Path]:
    """The figure of `accuracy_figure`, saved at `path` in each of `formats`."""
    return save_figure(accuracy_figure(splits, decisions), path, formats)


def accuracy_figure(splits: dict[str, tuple[Sequence[Case], float]], decisions: dict[str, dict[str, int]]):
    """One row per split (its cases and success radius d), two panels: revisits by r, A.O. by S⁻; one
    line per mapper from `decisions` (mapper → case id → its answer at the chosen threshold), named in
    one legend below the panels."""
    plt = _pyplot()
    fig, axes = plt.subplots(len(splits), 2, figsize=(10, 3.2 * len(splits)), squeeze=False, layout="constrained")
    for row, (name, (cases, d)) in enumerate(splits.items()):
        for m, (mapper, answer) in enumerate(decisions.items()):
            if not all(c.id in answer for c in cases):
                continue
            pred = np.array([[answer[c.id]] for c in cases])
            ok = success_matrix(pred, list(cases), d)[:, 0]
            for ax, bins in zip(axes[row], _series(cases, ok)):
                if not bins:
                    continue
                x = np.array([(lo + min(hi, lo + 0.5)) / 2 for lo, hi, *_ in bins]) + 0.008 * (m - len(decisions) / 2)
                y = np.array([b[4] for b in bins])
                err = np.array([[b[4] - b[5][0] for b in bins], [b[5][1] - b[4] for b in bins]])
                ax.errorbar(x, y, yerr=err, marker="o", ms=4, capsize=2, lw=1.2, color=f"C{m}", label=mapper)
        axes[row][0].set_title(f"{name}: revisits (A+P from r ≥ 0.9)", fontsize=9)
        axes[row][1].set_title(f"{name}: A.O. (novel places)", fontsize=9)
        axes[row][0].set_xlabel("r = S⁻ / S⁺ (bins: 0.5, 0.7, 0.9, 1, 1.25)")
        axes[row][1].set_xlabel("S⁻ (bins: 0.5, 0.65, 0.8)")
        for ax in axes[row]:
            ax.set_ylim(-0.02, 1.02)
            ax.grid(alpha=0.3)
            ax.set_ylabel("test accuracy at BLA_max")
    legend_below(fig, *unique_entries(axes))  # none when no run has a BLA_max threshold
    return fig
