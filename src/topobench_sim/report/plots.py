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
