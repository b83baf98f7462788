"""The VPRModel protocol (DESIGN §4) and the helpers every model shares."""

from __future__ import annotations

from typing import Protocol, Sequence, runtime_checkable

import numpy as np


@runtime_checkable
class VPRModel(Protocol):
    """A place descriptor: `id` names weights and any whitening uniquely; rows come out L2-normalised."""

    name: str
    id: str
    dim: int
    licence: str

    def embed(self, images: Sequence[np.ndarray], batch: int = 16, progress: bool = False) -> np.ndarray:
        """Descriptors of RGB uint8 images, float32 of shape (n, dim), rows L2-normalised."""
        ...


def l2_normalise(x: np.ndarray, eps: float = 1e-12) -> np.ndarray:
    """Rows scaled to unit length (a zero row stays zero), float32. Computed in float64 and rounded
    once, so that the bits do not depend on the summation order of the host's SIMD kernels."""
    x = np.asarray(x, dtype=np.float64)
    return (x / np.maximum(np.linalg.norm(x, axis=1, keepdims=True), eps)).astype(np.float32)


def batches(n: int, size: int, progress: bool, desc: str):
    """Index ranges of `size` over n items, with a progress bar when asked."""
    from tqdm import tqdm

    starts = range(0, n, max(1, size))
    bar = tqdm(starts, desc=desc, unit="batch", disable=None if progress and n > size else True, leave=False)
    for s in bar:
        yield s, min(n, s + size)
