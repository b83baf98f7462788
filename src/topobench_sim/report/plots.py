"""Figures written with matplotlib's non-interactive backend (no display needed), as PNG, PDF or SVG,
with no time stamps or tool versions in the files: the same inputs give the same bytes."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.rcParams.update({"svg.hashsalt": "topobench", "figure.dpi": 100})
    return plt


def legend_below(fig, handles: list, labels: list[str], xlabel: str | None = None, fontsize: float = 7.0):
    """A legend for the whole figure in a band below its panels, outside every plotting area so that it
    never covers a curve, in as many columns as fit the figure's width, headed by `xlabel` (the panels'
    shared x label, which sits just above the entries). The figure grows by the band, so the panels keep
    their size. The figure must use the constrained layout (`layout="constrained"`), which is told to
    leave the band free. Returns the legend, or None with no entries (the label is set all the same)."""
    if not handles:
        if xlabel:
            fig.supxlabel(xlabel, fontsize=10)
        return None
    renderer = fig.canvas.get_renderer()
    width = fig.get_figwidth() * fig.dpi
    for ncol in range(len(labels), 0, -1):  # the most columns whose legend fits the width
        legend = fig.legend(handles, labels, loc="lower center", bbox_to_anchor=(0.5, 0.0), ncol=ncol,
                            fontsize=fontsize, frameon=False, title=xlabel, title_fontsize=10)
        box = legend.get_window_extent(renderer)
        if box.width <= 0.98 * width or ncol == 1:
            break
        legend.remove()
    w, h = fig.get_size_inches()
    band = box.height / fig.dpi + 0.04  # inches, with a little room above the label
    fig.set_size_inches(w, h + band)
    low = band / (h + band)
    fig.get_layout_engine().set(rect=(0.0, low, 1.0, 1.0 - low))
    legend.set_in_layout(False)
    return legend


def unique_entries(axes) -> tuple[list, list[str]]:
    """The legend handles and labels of every axes in `axes`, each label once, in drawing order."""
    seen: dict[str, object] = {}
    for ax in np.ravel(axes):
        for handle, label in zip(*ax.get_legend_handles_labels()):
            seen.setdefault(label, handle)
    return list(seen.values()), list(seen)


FORMATS = ("png", "pdf", "svg")
_METADATA = {"png": {"Software": None}, "pdf": {"Creator": None, "Producer": None, "CreationDate": None},
             "svg": {"Creator": None, "Date": None}}


def save_figure(fig, path: Path, formats=("png",)) -> list[Path]:
    """Save `fig` at `path` in each format (the suffix replaced), then close it; the paths written."""
    import matplotlib.pyplot as plt

    out = []
    for fmt in formats:
        if fmt not in FORMATS:
            raise ValueError(f"unknown figure format {fmt!r}; use {', '.join(FORMATS)}")
        target = Path(path).with_suffix("." + fmt)
        fig.savefig(target, format=fmt, metadata=_METADATA[fmt])
        out.append(target)
    plt.close(fig)
    return out


def agreement_scatter(models: tuple[str, ...], scores: np.ndarray, correlation: np.ndarray, path: Path,
                      formats=("png",)) -> list[Path]:
    """Scatter of each model pair's similarity scores over the same image pairs, with their correlation."""
    plt = _pyplot()
    m = len(models)
    fig, axes = plt.subplots(max(m - 1, 1), max(m - 1, 1), figsize=(3.2 * max(m - 1, 1), 3.2 * max(m - 1, 1)),
                             squeeze=False)
    for i in range(1, m):
        for j in range(m - 1):
            ax = axes[i - 1][j]
            if j >= i:
                ax.axis("off")
                continue
            ax.scatter(scores[j], scores[i], s=8, alpha=0.6)
            ax.set_title(f"r = {correlation[i, j]:.2f}", fontsize=9)
            ax.set_xlabel(models[j], fontsize=8)
            ax.set_ylabel(models[i], fontsize=8)
    if m < 2:
        axes[0][0].hist(scores[0], bins=20)
        axes[0][0].set_xlabel(models[0])
    fig.suptitle("Similarity of the same image pairs under each model")
    fig.tight_layout()
    return save_figure(fig, path, formats)
