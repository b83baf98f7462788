"""Loading and preparing images for descriptors: RGB uint8 in, model-ready float arrays out."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from topobench_sim.errors import InputError

_INTERP = {"area": cv2.INTER_AREA, "bilinear": cv2.INTER_LINEAR, "bicubic": cv2.INTER_CUBIC}


def load_rgb(path: Path) -> np.ndarray:
    """Read an image file as an (H, W, 3) uint8 RGB array; one clear line if it is unreadable."""
    img = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if img is None:
        raise InputError(path, "not a readable image", "check the file or re-render it")
    return np.ascontiguousarray(img[:, :, ::-1])


def resize(img: np.ndarray, height: int, width: int, method: str = "area") -> np.ndarray:
    """Resize an image to exactly (height, width); 'area' when shrinking avoids aliasing."""
    if img.shape[:2] == (height, width):
        return img
    interp = _INTERP[method]
    if method == "area" and (img.shape[0] < height or img.shape[1] < width):
        interp = cv2.INTER_LINEAR
    return cv2.resize(img, (width, height), interpolation=interp)


def to_grey(img: np.ndarray) -> np.ndarray:
    """RGB uint8 → float32 grey in [0, 1]."""
    if img.ndim == 2:
        return img.astype(np.float32) / 255.0
    return cv2.cvtColor(img, cv2.COLOR_RGB2GRAY).astype(np.float32) / 255.0
