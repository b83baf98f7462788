"""Descriptors that need no weights: SeqSLAM's patch-normalised thumbnails and RatSLAM's view template."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from topobench_sim.vpr.images import resize, to_grey
from topobench_sim.vpr.model import l2_normalise


def patch_normalise(img: np.ndarray, patch: int) -> np.ndarray:
    """Each patch×patch block shifted to zero mean and scaled to unit standard deviation."""
    h, w = img.shape
    blocks = img[: h - h % patch, : w - w % patch].reshape(h // patch, patch, w // patch, patch)
    mean = blocks.mean(axis=(1, 3), keepdims=True)
    std = blocks.std(axis=(1, 3), keepdims=True)
    return ((blocks - mean) / np.maximum(std, 1e-6)).reshape(h - h % patch, w - w % patch)


@dataclass(frozen=True)
class SeqSLAMThumbnail:
    """SeqSLAM's image: grey, downsampled to 64×32, patch-normalised in 8×8 blocks; cosine ≈ correlation."""

    width: int = 64
    height: int = 32
    patch: int = 8
    name: str = "seqslam"
    licence: str = "no weights"

    @property
    def id(self) -> str:  # noqa: D102
        return f"seqslam-{self.width}x{self.height}p{self.patch}"

    @property
    def dim(self) -> int:  # noqa: D102
        return self.width * self.height

    def thumbnail(self, img: np.ndarray) -> np.ndarray:
        """The patch-normalised thumbnail, as an image."""
        return patch_normalise(to_grey(resize(img, self.height, self.width)), self.patch)

    def embed(self, images: Sequence[np.ndarray], batch: int = 16, progress: bool = False) -> np.ndarray:  # noqa: D102
        return l2_normalise(np.stack([self.thumbnail(im).ravel() for im in images]) if images else
                            np.zeros((0, self.dim)))


@dataclass(frozen=True)
class RatSLAMTemplate:
    """RatSLAM's local view: a crop block-averaged to a small grey template (60×10 by default).

    `template` gives the raw intensity template RatSLAM compares by shifted mean absolute
    difference; as a descriptor it is mean-centred and L2-normalised.
    """

    width: int = 60
    height: int = 10
    crop: tuple[float, float, float, float] = (0.0, 0.0, 1.0, 1.0)  # y0, x0, y1, x1 as image fractions
    name: str = "ratslam"
    licence: str = "no weights"

    @property
    def id(self) -> str:  # noqa: D102
        return f"ratslam-{self.width}x{self.height}"

    @property
    def dim(self) -> int:  # noqa: D102
        return self.width * self.height

    def template(self, img: np.ndarray) -> np.ndarray:
        """Block-averaged grey template in [0, 1], shape (height, width)."""
        h, w = img.shape[:2]
        y0, x0, y1, x1 = self.crop
        cropped = img[int(y0 * h): max(int(y1 * h), int(y0 * h) + 1), int(x0 * w): max(int(x1 * w), int(x0 * w) + 1)]
        return resize(to_grey(cropped), self.height, self.width, "area")

    def embed(self, images: Sequence[np.ndarray], batch: int = 16, progress: bool = False) -> np.ndarray:  # noqa: D102
        if not images:
            return np.zeros((0, self.dim), np.float32)
        t = np.stack([self.template(im).ravel() for im in images])
        return l2_normalise(t - t.mean(axis=1, keepdims=True))
