"""Small cases built from descriptors directly (no rendering), as the mappers' tests need."""

from __future__ import annotations

import hashlib

import numpy as np

from topobench_sim.mappers import CaseView
from topobench_sim.mappers.base import ImageSource
from topobench_sim.records import SplitParams


def make_view(map_desc: np.ndarray, test_desc: np.ndarray, inter_desc: np.ndarray | None = None,
              odometry: np.ndarray | None = None, images=None) -> CaseView:
    """A CaseView whose similarities are the given descriptors' cosines (rows are normalised here)."""
    def unit(x):
        x = np.asarray(x, float)
        return x / np.linalg.norm(x, axis=1, keepdims=True)
    inter_desc = np.zeros((0, map_desc.shape[1])) if inter_desc is None else inter_desc
    m, i, t = unit(map_desc), unit(inter_desc) if len(inter_desc) else inter_desc, unit(test_desc)
    desc = np.concatenate([m, i, t]) if len(i) else np.concatenate([m, t])
    n, ni, nt = len(m), len(i), len(t)
    total = n + ni + nt
    odometry = np.zeros((total, 3)) if odometry is None else odometry
    # Content keys, as a split gives them: mappers cache by them (FAB-MAP's words, RatSLAM's map phase).
    keys = tuple(hashlib.sha256(np.ascontiguousarray(images[k]).tobytes()).hexdigest() if images is not None
                 else f"img{k}" for k in range(total))
    source = ImageSource((lambda k: images[k]) if images is not None else (lambda k: np.zeros((8, 8, 3), np.uint8)), total)
    return CaseView(params=SplitParams(name="s", model="m", seed=0), n_map=n, n_inter=ni, n_test=nt, desc=desc,
                    sim=desc[n:] @ desc[: n + ni].T, odometry=odometry, image_keys=keys, images=source)
