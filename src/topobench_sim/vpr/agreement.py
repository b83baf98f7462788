"""Model agreement (the paper's analysis): do different VPR models find the same image pairs alike?

For a list of image pairs, each model gives one cosine per pair; agreement is the Pearson
correlation between two models' scores, and the summary the mean over all model pairs.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np

from topobench_sim.errors import InputError
from topobench_sim.io.fields import read_csv_rows
from topobench_sim.vpr.images import load_rgb
from topobench_sim.vpr.model import VPRModel


@dataclass(frozen=True)
class Agreement:
    """Per-pair similarities of each model and their correlation matrix."""

    models: tuple[str, ...]
    pairs: tuple[tuple[str, str], ...]
    scores: np.ndarray        # (models, pairs)
    correlation: np.ndarray   # (models, models)

    @property
    def mean_correlation(self) -> float:
        """Mean of the off-diagonal correlations (NaN with one model)."""
        m = len(self.models)
        if m < 2:
            return float("nan")
        off = self.correlation[~np.eye(m, dtype=bool)]
        return float(np.mean(off))


def read_pairs(path: Path) -> list[tuple[Path, Path]]:
    """A CSV with columns image_a,image_b (paths relative to the CSV's folder)."""
    path = Path(path)
    if not path.is_file():
        raise InputError(path, "file not found", "a CSV with columns image_a,image_b")
    lines = read_csv_rows(path)
    rows = [dict(zip(lines[0], r)) for r in lines[1:] if r] if lines else []
    if not rows or set(rows[0]) != {"image_a", "image_b"}:
        raise InputError(path, "header must be image_a,image_b", "one image pair per line")
    pairs = []
    for line_no, r in enumerate(rows, start=2):
        a, b = path.parent / r["image_a"], path.parent / r["image_b"]
        for col, p in (("image_a", a), ("image_b", b)):
            if not p.is_file():
                raise InputError(path, f"line {line_no}, column '{col}': {p} does not exist")
        pairs.append((a, b))
    if len(pairs) < 3:
        raise InputError(path, f"{len(pairs)} pairs", "a correlation needs at least 3 pairs")
    return pairs


def pair_scores(model: VPRModel, pairs: Sequence[tuple[Path, Path]], batch: int = 16, progress: bool = False) -> np.ndarray:
    """Cosine of each pair under one model; every distinct image is embedded once."""
    images = sorted({p for pair in pairs for p in pair})
    index = {p: i for i, p in enumerate(images)}
    desc = model.embed([load_rgb(p) for p in images], batch=batch, progress=progress)
    a = desc[[index[p] for p, _ in pairs]]
    b = desc[[index[q] for _, q in pairs]]
    return np.sum(a * b, axis=1)


def agreement_from_scores(model_ids: Sequence[str], pairs: Sequence[tuple[str, str]], scores: np.ndarray) -> Agreement:
    """The agreement of (models, pairs) similarity scores computed elsewhere (e.g. from cached descriptors)."""
    scores = np.asarray(scores)
    if scores.shape != (len(model_ids), len(pairs)):
        raise ValueError(f"scores of shape {scores.shape} for {len(model_ids)} models and {len(pairs)} pairs")
    corr = np.corrcoef(scores) if len(model_ids) > 1 else np.ones((1, 1))
    return Agreement(tuple(model_ids), tuple((str(a), str(b)) for a, b in pairs), scores, np.atleast_2d(corr))


def agreement(models: Sequence, pairs: Sequence[tuple[Path, Path]], progress: bool = False) -> Agreement:
    """Scores of every model on every pair and their Pearson correlation matrix. A VLAD (patch) model is
    given a vocabulary fitted on the pairs' own images: the domain's images, as a split fits it on its map."""
    ready = [fitted_on_pairs(m, pairs, progress) for m in models]
    scores = np.stack([pair_scores(m, pairs, progress=progress) for m in ready])
    return agreement_from_scores([m.id for m in ready], pairs, scores)


def fitted_on_pairs(model, pairs: Sequence[tuple[Path, Path]], progress: bool = False) -> VPRModel:
    """`model` itself, or for a patch model, VLAD over a vocabulary fitted on the distinct images of `pairs`."""
    from topobench_sim.vpr.split_models import vocabulary_from_frames
    from topobench_sim.vpr.vlad import PatchModel, VladModel

    if not isinstance(model, PatchModel):
        return model
    images = sorted({p for pair in pairs for p in pair})
    return VladModel(model, vocabulary_from_frames(model, images, model.vocabulary_k, progress=progress))
