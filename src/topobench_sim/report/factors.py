"""Difficulty factors in pictures and tables (docs/inspect.md): their distributions per type (`topobench
stats`), and each mapper's test accuracy against them at its BLA_max threshold, with 95% Jeffreys
intervals, revisits and A.O. apart (`topobench report`). The bins are scoring/bins.py's."""

from __future__ import annotations

import html
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from topobench_sim.records import CASE_TYPES, FACTORS, Case, MeasureParams
from topobench_sim.report.plots import _pyplot, save_figure
from topobench_sim.report.tables import _md
from topobench_sim.scoring.bins import (GROUP_NAMES, NOVEL, REVISIT, FactorBin, bin_label, condition_label,
                                        factor_bins, factor_edges, factor_value)
from topobench_sim.scoring.rates import Rate
from topobench_sim.scoring.success import success_matrix

FACTOR_LABELS = {"aliased_extent": "aliased extent (test keyframes)", "lateral_m": "viewpoint gap: lateral (m)",
                 "yaw_deg": "viewpoint gap: yaw (°)", "spacing_ratio": "spacing ratio (test / map step)",
                 "condition_pair": "conditions (map → test)"}
TYPE_COLOURS = {"A+P": "C3", "P.O.": "C0", "A.O.": "C2"}


def _spread(values: list[float]) -> str:
    if not values:
        return "—"
    q1, med, q3 = np.quantile(values, [0.25, 0.5, 0.75])
    return f"{med:.3g} ({q1:.3g}–{q3:.3g})"


def factor_table(splits: Sequence[tuple[str, Sequence[Case]]]) -> str:
    """Per split and type: cases with factors, each numeric factor's median (quartiles), the condition
    pairs with their counts; a split of schema 2 (no factors) says so in one row."""
    rows = []
    for name, cases in splits:
        if all(c.factors is None for c in cases):
            rows.append([name, "—", str(len(cases)), "no factors (schema 2)", "", "", "", ""])
            continue
        for t in CASE_TYPES:
            sub = [c for c in cases if c.type == t and c.factors is not None]
            cells = []
            for f in ("aliased_extent", "lateral_m", "yaw_deg", "spacing_ratio"):
                cells.append(_spread([v for v in (factor_value(c, f) for c in sub) if not np.isnan(v)]))
            pairs: dict[str, int] = {}
            for c in sub:
                pairs[condition_label(c)] = pairs.get(condition_label(c), 0) + 1
            rows.append([name, t, str(len(sub))] + cells + [", ".join(f"{k} {v}" for k, v in sorted(pairs.items())) or "—"])
    return _md(["split", "type", "cases", "aliased extent", "lateral (m)", "yaw (°)", "spacing ratio", "conditions"],
               rows) + "\n\nMedian (quartiles) per type; definitions in docs/protocol.md, \"Why is a case hard?\"."


def _numeric_bins(factor: str, measure: MeasureParams, values: list[np.ndarray]) -> np.ndarray:
    """Histogram bins of a factor: one per integer for the extent, the ground-truth range for the gap."""
    if factor == "aliased_extent":
        return np.arange(-0.5, measure.L - measure.la + 2.0)  # −0.5, 0.5, …, L − L_a + 1.5
    if factor in ("lateral_m", "yaw_deg"):
        return np.linspace(0.0, factor_edges(factor, measure).r[-1], 16)
    pooled = np.concatenate(values) if values else np.zeros(0)
    lo, hi = (float(pooled.min()), float(pooled.max())) if len(pooled) else (0.0, 2.0)
    return np.linspace(min(lo, 0.9), max(hi, 1.1) + 1e-9, 16)


def factor_histograms(splits: Mapping[str, tuple[Sequence[Case], MeasureParams]], path: Path,
                      formats=("png",)) -> list[Path]:
    """One row per split, one panel per factor: histograms per type of each numeric factor (A.O. cases
    have no viewpoint gap), condition pairs as counts per type."""
    plt = _pyplot()
    fig, axes = plt.subplots(len(splits), len(FACTORS), figsize=(3.3 * len(FACTORS), 2.9 * len(splits)), squeeze=False)
    for row, (name, (cases, measure)) in enumerate(splits.items()):
        for ax, factor in zip(axes[row], FACTORS):
            by_type = {t: [c for c in cases if c.type == t and c.factors is not None] for t in CASE_TYPES}
            if factor == "condition_pair":
                labels = sorted({condition_label(c) for sub in by_type.values() for c in sub})
                x = np.arange(len(labels))
                for i, t in enumerate(CASE_TYPES):
                    counts = [sum(condition_label(c) == lab for c in by_type[t]) for lab in labels]
                    ax.bar(x + 0.27 * (i - 1), counts, 0.27, color=TYPE_COLOURS[t], label=t)
                ax.set_xticks(x, labels, fontsize=7, rotation=20)
            else:
                vals = {t: np.array([v for v in (factor_value(c, factor) for c in sub) if not np.isnan(v)])
                        for t, sub in by_type.items()}
                bins = _numeric_bins(factor, measure, [v for v in vals.values() if len(v)])
                for t, v in vals.items():
                    if len(v):
                        ax.hist(np.clip(v, bins[0], bins[-1]), bins=bins, histtype="step", lw=1.4,
                                color=TYPE_COLOURS[t], label=f"{t} ({len(v)})")
            ax.set_xlabel(FACTOR_LABELS[factor], fontsize=8)
            ax.set_title(name if factor == FACTORS[0] else "", fontsize=9, loc="left")
            if ax.get_legend_handles_labels()[0]:
                ax.legend(fontsize=6)
        axes[row][0].set_ylabel("cases")
    fig.tight_layout()
    return save_figure(fig, path, formats)


def _bins_by_mapper(cases: Sequence[Case], d: float, measure: MeasureParams,
                    decisions: Mapping[str, Mapping[str, int]]) -> dict[str, list[FactorBin]]:
    """Per mapper whose decisions cover the split's test cases: its factor bins (scoring/bins.py)."""
    test = [c for c in cases if c.role == "test"]
    out = {}
    for mapper, answer in decisions.items():
        if not test or not all(c.id in answer for c in test):
            continue
        ok = success_matrix(np.array([[answer[c.id]] for c in test]), test, d)[:, 0]
        out[mapper] = factor_bins(test, ok, measure)
    return out


def _axis_labels(factor: str, measure: MeasureParams, bins: list[FactorBin]) -> list[str]:
    if factor == "condition_pair":
        return sorted({b.label for b in bins})
    e = factor_edges(factor, measure).r
    return [bin_label(e[i], e[i + 1], i == len(e) - 2) for i in range(len(e) - 1)]


def accuracy_vs_factors(splits: Mapping[str, tuple[Sequence[Case], float, MeasureParams]],
                        decisions: Mapping[str, Mapping[str, int]], path: Path, formats=("png",)) -> list[Path]:
    """One row per split (its cases, success radius, measure), one panel per factor: each mapper's test
    accuracy per bin at the threshold of `decisions` (BLA_max), 95% Jeffreys intervals as error bars,
    revisits (filled circles) and A.O. (open squares) apart where the factor applies; bins are not joined
    by lines (an empty bin between two is no trend)."""
    plt = _pyplot()
    fig, axes = plt.subplots(len(splits), len(FACTORS), figsize=(3.4 * len(FACTORS), 3.0 * len(splits) + 0.4),
                             squeeze=False, sharey=True)
    for row, (name, (cases, d, measure)) in enumerate(splits.items()):
        per = _bins_by_mapper(cases, d, measure, decisions)
        for ax, factor in zip(axes[row], FACTORS):
            mine = {m: [b for b in bins if b.factor == factor] for m, bins in per.items()}
            labels = _axis_labels(factor, measure, [b for bins in mine.values() for b in bins])
            for m, (mapper, bins) in enumerate(mine.items()):
                for g, (group, marker, fill) in enumerate(((REVISIT, "o", f"C{m}"), (NOVEL, "s", "white"))):
                    sel = [b for b in bins if b.group == group and b.label in labels]
                    if not sel:
                        continue
                    x = np.array([labels.index(b.label) for b in sel]) + 0.3 * ((2 * m + g + 0.5) / (2 * len(mine)) - 0.5)
                    rates = [Rate(b.k, b.n) for b in sel]
                    y = np.array([r.rate for r in rates])
                    err = np.array([[r.rate - r.ci[0] for r in rates], [r.ci[1] - r.rate for r in rates]])
                    ax.errorbar(x, y, yerr=err, ls="none", marker=marker, ms=4, mfc=fill, capsize=2, lw=1.1,
                                color=f"C{m}", label=f"{mapper}, {GROUP_NAMES[group]}")
            ax.set_xticks(np.arange(len(labels)), labels, fontsize=6, rotation=30)
            ax.set_xlim(-0.5, max(len(labels), 1) - 0.5)
            ax.set_xlabel(FACTOR_LABELS[factor], fontsize=8)
            ax.set_ylim(-0.02, 1.02)
            ax.grid(alpha=0.3)
        axes[row][0].set_ylabel(f"{name}\ntest accuracy at BLA_max", fontsize=8)
    handles, labels = axes[0][0].get_legend_handles_labels()
    if handles:
        fig.legend(handles, labels, fontsize=7, loc="upper center", ncol=min(6, len(labels)))
    fig.tight_layout(rect=(0, 0, 1, 0.93 if handles else 1))
    return save_figure(fig, path, formats)


def factor_accuracy_markdown(splits: Mapping[str, tuple[Sequence[Case], float, MeasureParams]],
                             decisions: Mapping[str, Mapping[str, int]]) -> str:
    """The numbers of `accuracy_vs_factors`: per split, mapper, factor, group and bin, k/n, the accuracy
    and its 95% Jeffreys interval."""
    rows = []
    for name, (cases, d, measure) in splits.items():
        for mapper, bins in _bins_by_mapper(cases, d, measure, decisions).items():
            for b in bins:
                r = Rate(b.k, b.n)
                rows.append([name, mapper, b.factor, GROUP_NAMES[b.group], b.label, f"{b.k}/{b.n}",
                             f"{r.rate:.3f} [{r.ci[0]:.3f}, {r.ci[1]:.3f}]"])
    if not rows:
        return "No mapper has a BLA_max threshold, or no split stores difficulty factors: nothing to bin."
    return _md(["split", "mapper", "factor", "group", "bin", "k/n", "accuracy [95% CI]"], rows)


def factor_section(splits: Mapping[str, tuple[Sequence[Case], float, MeasureParams]],
                   decisions: Mapping[str, Mapping[str, int]], folder: Path, formats=("png",)) -> str:
    """The report page's section: the figure and table of accuracy against the difficulty factors,
    written beside the page as factors.png and factors.md."""
    from topobench_sim.report.page import inline_png, markdown_html

    table = factor_accuracy_markdown(splits, decisions)
    (Path(folder) / "factors.md").write_text(
        "# Accuracy against difficulty factors\n\nTest cases, each mapper at its BLA_max threshold (chosen on the "
        "validation cases).\n\n" + table + "\n", encoding="utf-8")
    accuracy_vs_factors(splits, decisions, Path(folder) / "factors.png", formats)
    return ("<h2>Accuracy against difficulty factors</h2><p>" + html.escape(
        "Test cases, each mapper at its BLA_max threshold (chosen on the validation cases); 95% Jeffreys intervals; "
        "revisits and A.O. apart (A.O. cases have no viewpoint gap). Definitions: docs/protocol.md, "
        "\"Why is a case hard?\".") + "</p>" + inline_png(Path(folder) / "factors.png") + markdown_html(table))
