"""Small cases built from descriptors directly (no rendering), as the mappers' tests need."""

from __future__ import annotations

import numpy as np

from topobench_sim.mappers import CaseView
from topobench_sim.records import Case, SeqRef, SplitParams


def make_view(map_desc: np.ndarray, test_desc: np.ndarray, inter_desc: np.ndarray | None = None,
              poses: np.ndarray | None = None, odometry: np.ndarray | None = None, images=None, training=()) -> CaseView:
    """A CaseView whose similarities are the given descriptors' cosines (rows are normalised here)."""
    def unit(x):
        x = np.asarray(x, float)
        return x / np.linalg.norm(x, axis=1, keepdims=True)
    inter_desc = np.zeros((0, map_desc.shape[1])) if inter_desc is None else inter_desc
    m, i, t = unit(map_desc), unit(inter_desc) if len(inter_desc) else inter_desc, unit(test_desc)
    desc = np.concatenate([m, i, t]) if len(i) else np.concatenate([m, t])
    n, ni, nt = len(m), len(i), len(t)
    case = Case(id="c", env="e", type="P.O.", variant="loop" if ni else "kidnapped", role="test",
                map=SeqRef("m", tuple(range(n))), intermediate=SeqRef("t", tuple(range(ni))),
                test=SeqRef("t", tuple(range(ni, ni + nt))), gt=tuple(((0,),) * nt), route_to_gt=tuple([0.0] * (n + ni)),
                s_plus=None, s_minus=None, ratio=None, distractor=None)
    total = n + ni + nt
    poses = np.zeros((total, 3)) if poses is None else poses
    odometry = np.zeros((total, 3)) if odometry is None else odometry
    paths = tuple(f"img{k}" for k in range(total))
    loader = (lambda p: images[int(str(p)[3:])]) if images is not None else None
    return CaseView(case=case, params=SplitParams(name="s", model="m", seed=0), n_map=n, n_inter=ni, n_test=nt,
                    desc=desc, sim=desc[n:] @ desc[: n + ni].T, poses=poses, s=np.arange(total, dtype=float),
                    odometry=odometry, image_paths=paths, training=training, image_loader=loader)
