"""Figures written as PNG with matplotlib's non-interactive backend (no display needed)."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.rcParams.update({"svg.hashsalt": "topobench", "figure.dpi": 100})
    return plt


def agreement_scatter(models: tuple[str, ...], scores: np.ndarray, correlation: np.ndarray, path: Path) -> None:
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
    fig.savefig(path, metadata={"Software": None})
    plt.close(fig)
