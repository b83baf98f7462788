"""Procedural textures (numpy, seeded): noise, tiles, wood, wallpaper, carpet and posters.

Rich enough for a learned descriptor to tell rooms apart; a twin reuses the same seeds.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

SIZE = 128
PALETTES: dict[str, list[tuple[int, int, int]]] = {
    "neutral": [(200, 198, 190), (170, 170, 165), (120, 118, 112), (220, 215, 205), (90, 92, 95)],
    "warm": [(196, 150, 110), (170, 100, 70), (225, 200, 160), (140, 80, 50), (230, 180, 120)],
    "cool": [(120, 150, 190), (90, 120, 140), (180, 200, 215), (60, 90, 120), (150, 190, 180)],
    "mixed": [(200, 90, 80), (80, 150, 200), (220, 200, 90), (90, 170, 110), (170, 120, 190), (230, 230, 225),
              (110, 90, 80), (60, 70, 90)],
}
KINDS = ("noise", "tiles", "wood", "wallpaper", "carpet", "poster", "plain")


@dataclass(frozen=True)
class TextureSpec:
    """What a texture is made from; equal specs give equal pixels."""

    kind: str
    seed: int
    palette: str = "mixed"


def _colour(rng: np.random.Generator, palette: str) -> np.ndarray:
    base = np.array(PALETTES[palette][rng.integers(len(PALETTES[palette]))], float)
    return np.clip(base + rng.normal(0, 18, 3), 0, 255)


def _smooth_noise(rng: np.random.Generator, cells: int) -> np.ndarray:
    small = rng.random((cells, cells)).astype(np.float32)
    tiled = np.tile(small, (3, 3))
    big = cv2.resize(tiled, (SIZE * 3, SIZE * 3), interpolation=cv2.INTER_CUBIC)
    return big[SIZE:2 * SIZE, SIZE:2 * SIZE]  # the middle tile wraps seamlessly


def make_texture(spec: TextureSpec) -> np.ndarray:
    """An RGB uint8 SIZE×SIZE image for `spec` (seamless where the kind repeats)."""
    rng = np.random.default_rng(spec.seed)
    a, b = _colour(rng, spec.palette), _colour(rng, spec.palette)
    yy, xx = np.mgrid[0:SIZE, 0:SIZE].astype(np.float32) / SIZE
    if spec.kind == "plain":
        t = 0.5 + 0.08 * (_smooth_noise(rng, 16) - 0.5)
    elif spec.kind == "noise":
        t = 0.6 * _smooth_noise(rng, 4) + 0.4 * _smooth_noise(rng, 16)
    elif spec.kind == "tiles":
        n = int(rng.integers(2, 6))
        grout = ((xx * n) % 1 < 0.06) | ((yy * n) % 1 < 0.06)
        checker = ((np.floor(xx * n) + np.floor(yy * n)) % 2).astype(np.float32)
        t = np.where(grout, 0.0, 0.35 + 0.5 * checker * rng.random() + 0.15 * _smooth_noise(rng, 32))
    elif spec.kind == "wood":
        k = int(rng.integers(3, 8))
        t = 0.5 + 0.5 * np.sin(2 * np.pi * (yy * k + 0.3 * _smooth_noise(rng, 8)) * 2)
        t = 0.7 * t + 0.3 * _smooth_noise(rng, 32)
    elif spec.kind == "wallpaper":
        k = int(rng.integers(2, 7))
        stripes = (np.sin(2 * np.pi * xx * k) > rng.uniform(-0.5, 0.5)).astype(np.float32)
        dots = ((np.sin(2 * np.pi * xx * k * 2) * np.sin(2 * np.pi * yy * k * 2)) > 0.7).astype(np.float32)
        t = 0.55 * stripes + 0.35 * dots + 0.1 * _smooth_noise(rng, 16)
    elif spec.kind == "carpet":
        t = 0.5 * _smooth_noise(rng, 64) + 0.5 * _smooth_noise(rng, 8)
    elif spec.kind == "poster":
        return _poster(rng, spec.palette)
    else:
        raise ValueError(f"unknown texture kind {spec.kind!r}")
    img = a[None, None, :] * (1 - t[..., None]) + b[None, None, :] * t[..., None]
    return np.clip(img, 0, 255).astype(np.uint8)


def _poster(rng: np.random.Generator, palette: str) -> np.ndarray:
    """A distinctive picture: a background and a few bold shapes and bars."""
    img = np.zeros((SIZE, SIZE, 3), np.uint8)
    img[:] = _colour(rng, palette).astype(np.uint8)
    for _ in range(int(rng.integers(3, 7))):
        colour = tuple(int(c) for c in _colour(rng, "mixed"))
        kind = rng.integers(3)
        c = tuple(int(v) for v in rng.integers(10, SIZE - 10, 2))
        if kind == 0:
            cv2.circle(img, c, int(rng.integers(8, 40)), colour, -1, lineType=cv2.LINE_AA)
        elif kind == 1:
            d = tuple(int(v) for v in rng.integers(10, SIZE - 10, 2))
            cv2.rectangle(img, c, d, colour, -1)
        else:
            pts = rng.integers(0, SIZE, (3, 2)).astype(np.int32)
            cv2.fillPoly(img, [pts], colour, lineType=cv2.LINE_AA)
    cv2.rectangle(img, (0, 0), (SIZE - 1, SIZE - 1), (30, 30, 30), 4)
    return img
