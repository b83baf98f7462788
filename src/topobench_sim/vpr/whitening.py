"""PCA whitening of descriptors: mean removal plus a projection fitted on traversals that are not
evaluated, so that unrelated places score near 0 (DESIGN §3, score scale). Stored as a small .npz."""

from __future__ import annotations

import hashlib
import io
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np

from topobench_sim.errors import InputError
from topobench_sim.io.atomic import write_bytes_atomic
from topobench_sim.vpr.model import VPRModel, l2_normalise


@dataclass(frozen=True)
class Whitening:
    """x ↦ normalise((x − mean) · proj), fitted for descriptors of model `base_id`."""

    mean: np.ndarray
    proj: np.ndarray
    base_id: str

    @property
    def digest(self) -> str:
        """Short hash of the transform; part of the whitened model's id."""
        h = hashlib.sha256(self.mean.astype(np.float32).tobytes() + self.proj.astype(np.float32).tobytes())
        return h.hexdigest()[:8]

    @property
    def dim(self) -> int:
        """Output dimension."""
        return int(self.proj.shape[1])

    def apply(self, desc: np.ndarray) -> np.ndarray:
        """Whitened, L2-normalised descriptors."""
        return l2_normalise((np.asarray(desc, np.float32) - self.mean) @ self.proj)

    def save(self, path: Path) -> None:
        """Write the transform as .npz (arrays and the base model id)."""
        buf = io.BytesIO()
        np.savez(buf, mean=self.mean.astype(np.float32), proj=self.proj.astype(np.float32),
                 base_id=np.array(self.base_id))
        write_bytes_atomic(Path(path), buf.getvalue())


def load_whitening(path: Path) -> Whitening:
    """Read a whitening .npz written by `Whitening.save`."""
    path = Path(path)
    if not path.is_file():
        raise InputError(path, "whitening file not found", "fit one with `topobench vpr whiten`")
    try:
        with np.load(path, allow_pickle=False) as z:
            w = Whitening(mean=z["mean"], proj=z["proj"], base_id=str(z["base_id"]))
    except (KeyError, ValueError, OSError) as exc:
        raise InputError(path, f"not a whitening file: {exc}", "fit it again") from None
    if w.mean.ndim != 1 or w.proj.ndim != 2 or w.proj.shape[0] != w.mean.shape[0]:
        raise InputError(path, f"mean {w.mean.shape} and projection {w.proj.shape} do not fit together")
    return w


def fit_whitening(desc: np.ndarray, dim: int = 64, base_id: str = "") -> Whitening:
    """Fit mean and PCA-whitening projection to `dim` dimensions on (n, D) training descriptors."""
    x = np.asarray(desc, dtype=np.float64)
    if x.ndim != 2 or x.shape[0] <= dim:
        raise ValueError(f"whitening to {dim} dimensions needs more than {dim} training descriptors, got {x.shape[0]}")
    mean = x.mean(axis=0)
    _, s, vt = np.linalg.svd(x - mean, full_matrices=False)
    var = s[:dim] ** 2 / (x.shape[0] - 1)
    # Fix each component's sign (largest loading positive) so the same data give the same bytes.
    signs = np.sign(vt[:dim][np.arange(dim), np.argmax(np.abs(vt[:dim]), axis=1)])
    proj = (vt[:dim] * signs[:, None]).T / np.sqrt(var + 1e-9 * var.max())
    return Whitening(mean.astype(np.float32), proj.astype(np.float32), base_id)


class WhitenedModel:
    """A model followed by its whitening; the id says both, so cached rows never mix."""

    def __init__(self, base: VPRModel, whitening: Whitening) -> None:
        if whitening.base_id and whitening.base_id != base.id:
            raise InputError(whitening.base_id, f"whitening was fitted for {whitening.base_id}, not {base.id}",
                             "fit it on this model's descriptors")
        self.base, self.whitening = base, whitening
        self.name = f"{base.name}+pw{whitening.dim}"
        self.id = f"{base.id}+pw{whitening.dim}-{whitening.digest}"
        self.dim = whitening.dim
        self.licence = base.licence

    def embed(self, images: Sequence[np.ndarray], batch: int = 16, progress: bool = False) -> np.ndarray:
        """Base descriptors, whitened and L2-normalised."""
        return self.whitening.apply(self.base.embed(images, batch, progress))
