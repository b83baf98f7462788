"""Bring your own descriptors: a VPR model backed by a folder of per-traversal `.npy` files computed
elsewhere (MegaLoc, BoQ, …), usable for typing and for the learned baselines like any model.

Layout (the descriptor cache's own): `FOLDER/<traversal>.npy`, float32 (or float64), one row per row
of that traversal's frames.csv; optionally `FOLDER/<traversal>.index.json` with the `image_sha256` of
each row (then a row whose image changed is refused). Rows are L2-normalised on reading (unit float32
rows are kept bit for bit). Name it as
`npy:FOLDER` wherever a model is asked for.
"""

from __future__ import annotations

import hashlib
from pathlib import Path
from typing import Sequence

import numpy as np

from topobench_sim.errors import InputError
from topobench_sim.io.fields import Fields, load_json
from topobench_sim.vpr.model import l2_normalise

PREFIX = "npy:"


class PrecomputedModel:
    """Descriptors looked up per traversal instead of computed from images."""

    licence = "as the descriptors' source says"

    def __init__(self, folder: Path) -> None:
        self.folder = Path(folder)
        files = sorted(self.folder.glob("*.npy")) if self.folder.is_dir() else []
        if not files:
            raise InputError(self.folder, "no <traversal>.npy descriptor files", "one .npy per traversal (docs/vpr.md)")
        first = self._load(files[0])
        self.dim = int(first.shape[1])
        h = hashlib.sha256()
        for f in files:
            h.update(f.name.encode() + b"\0" + f.read_bytes())
        self.name = f"npy-{self.folder.name}"
        self.id = f"{self.name}-{h.hexdigest()[:8]}"

    def _load(self, path: Path) -> np.ndarray:
        try:
            a = np.load(path, allow_pickle=False)
        except (ValueError, OSError) as exc:
            raise InputError(path, f"not a readable .npy array: {exc}") from None
        if a.ndim != 2 or a.dtype.kind != "f" or not np.isfinite(a).all():
            raise InputError(path, f"expected a finite float array (rows, dim), got {a.shape} {a.dtype}")
        return a

    def rows(self, traversal: str, hashes: Sequence[str]) -> np.ndarray:
        """The descriptors of one traversal, checked against its frames (their count and image hashes)."""
        path = self.folder / f"{traversal}.npy"
        if not path.is_file():
            raise InputError(path, "file not found", f"the folder holds no descriptors for traversal {traversal!r}")
        a = self._load(path)
        if a.shape != (len(hashes), self.dim):
            raise InputError(path, f"{a.shape[0]} rows of dimension {a.shape[1]} for {len(hashes)} frames of dimension "
                             f"{self.dim}", "one row per row of frames.csv")
        index = self.folder / f"{traversal}.index.json"
        if index.is_file():
            stored = Fields(load_json(index), index).list("image_sha256")
            bad = next((i for i, (a_, b) in enumerate(zip(stored, hashes)) if a_ != b), None)
            if len(stored) != len(hashes) or bad is not None:
                raise InputError(index, f"row {bad if bad is not None else len(stored)}: the image hash differs from "
                                 "the traversal's image", "recompute the descriptors of the changed images")
        norms = np.linalg.norm(a, axis=1)
        if a.dtype == np.float32 and np.all(np.abs(norms - 1) < 1e-6):
            return a  # already unit rows: kept bit for bit, so they give the model's own similarities
        return l2_normalise(a)

    def embed(self, images, batch: int = 16, progress: bool = False) -> np.ndarray:
        """Not possible: these descriptors come per traversal (the cache asks `rows` instead)."""
        raise InputError(self.folder, "precomputed descriptors cannot embed new images", "compute them where they came from")
