"""Accuracy of each case type and BLA against the threshold, all mappers, as in the paper's figure."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from topobench_sim.records import CASE_TYPES
from topobench_sim.report.plots import _pyplot, legend_below, save_figure, unique_entries


def curves_png(summaries: dict, ranges: dict, path: Path, labels: dict | None = None, formats=("png",)) -> list[Path]:
    """The figure of `curves_figure`, saved at `path` in each of `formats`."""
    return save_figure(curves_figure(summaries, ranges, labels), path, formats)


def curves_figure(summaries: dict, ranges: dict, labels: dict | None = None):
    """Four panels (A+P, P.O., A.O., BLA) of test figures against τ; each mapper's τ is drawn as the
    fraction of its declared score range so that mappers with different scales share an axis, from
    the most permissive threshold (0) to the strictest (1): every score is oriented so that a larger
    τ never accepts more. `labels` names what each mapper's τ thresholds. One legend below the panels
    names every mapper (so that it covers no curve, however many runs a report merges)."""
    labels = labels or {}
    plt = _pyplot()
    fig, axes = plt.subplots(1, 4, figsize=(15, 3.6), sharey=True, layout="constrained")
    for m, (name, summary) in enumerate(summaries.items()):
        if not summary.sweep:
            continue
        taus = np.array([r.tau for r in summary.sweep])
        lo, hi = ranges.get(name) or (taus.min(), taus.max())
        x = (taus - lo) / ((hi - lo) or 1.0)
        for ax, t in zip(axes, CASE_TYPES + ("BLA",)):
            if t == "BLA":
                y = [np.nan if r.test.bla is None else r.test.bla for r in summary.sweep]
            else:
                y = [np.nan if r.test.rates[t].rate is None else r.test.rates[t].rate for r in summary.sweep]
            ax.plot(x, y, color=f"C{m}", lw=1.5, label=f"{name} ({labels[name]})" if labels.get(name) else name)
        op = summary.operating_points.get("bla_max")
        if op is not None and op.tau is not None:
            axes[3].plot([(op.tau - lo) / ((hi - lo) or 1.0)], [op.test.bla if op.test.bla is not None else np.nan],
                         "o", color=f"C{m}", ms=5)
    for ax, t in zip(axes, CASE_TYPES + ("BLA",)):
        ax.set_title(f"L_{t}" if t != "BLA" else "BLA (● = BLA_max)")
        ax.set_ylim(-0.02, 1.02)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("test accuracy")
    legend_below(fig, *unique_entries(axes),
                 xlabel="τ: fraction of each mapper's score range (0 permissive → 1 strict)")
    return fig
