"""Whitening of descriptors: mean removal plus a projection fitted on traversals that are not
evaluated, so that unrelated places score near 0 (DESIGN §3, score scale). Stored as a small .npz.

Two kinds: `pw`, PCA whitening (no labels), and `lw`, the supervised "learned whitening" of
Radenović, Tolias & Chum (TPAMI 2018), fitted on same-place / different-place pairs of rendered
training worlds (`same_place_pairs` finds them from the known poses)."""

from __future__ import annotations

import hashlib
import io
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np
import scipy.sparse

from topobench_sim.errors import InputError
from topobench_sim.io.atomic import write_bytes_atomic
from topobench_sim.vpr.model import VPRModel, l2_normalise


KINDS = ("pw", "lw")  # PCA whitening; learned (supervised) whitening
STORED_BITS = 16  # significant bits a fitted transform keeps (steps of 2^-16 of the next power of two)


def stored_transform(x: np.ndarray) -> np.ndarray:
    """A fitted mean or projection rounded to `STORED_BITS` significant bits, as float32. Refitted on
    another host, the float64 SVD differs in its last bits and 1–8 of 81 920 float32 values came out one
    ulp apart (OpenBLAS AVX-512 against AVX2; docs/protocol.md): rounded to 16 bits, the transform, its
    digest and the model id are the same there too (no value of the demo's two fits crossed an edge at
    16 bits; the odds grow 2× per bit kept)."""
    mant, exp = np.frexp(np.asarray(x, dtype=np.float64))
    return np.ldexp(np.round(mant * 2.0 ** STORED_BITS) / 2.0 ** STORED_BITS, exp).astype(np.float32)


@dataclass(frozen=True)
class Whitening:
    """x ↦ normalise((x − mean) · proj), fitted for descriptors of model `base_id`; `kind` says how
    it was fitted ('pw' PCA, 'lw' supervised) and names it in the whitened model's id."""

    mean: np.ndarray
    proj: np.ndarray
    base_id: str
    kind: str = "pw"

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
        """Whitened, L2-normalised descriptors (float32). The product is taken in float64: in float32
        the host's BLAS kernel (AVX-512 or AVX2) moved the last bits of every row
        (benchmarks/numeric_drift.py), in float64 the rounding to float32 hides its order."""
        x = np.asarray(desc, np.float32).astype(np.float64) - self.mean.astype(np.float64)
        return l2_normalise(x @ self.proj.astype(np.float64))

    @property
    def tag(self) -> str:
        """'pw64', 'lw64': kind and dimension, as model names and ids carry them."""
        return f"{self.kind}{self.dim}"

    def save(self, path: Path) -> None:
        """Write the transform as .npz (arrays, the base model id, and the kind unless it is 'pw', so a
        PCA whitening keeps the bytes it had before kinds existed: split manifests pin them)."""
        buf = io.BytesIO()
        extra = {} if self.kind == "pw" else {"kind": np.array(self.kind)}
        np.savez(buf, mean=self.mean.astype(np.float32), proj=self.proj.astype(np.float32),
                 base_id=np.array(self.base_id), **extra)
        write_bytes_atomic(Path(path), buf.getvalue())


def load_whitening(path: Path) -> Whitening:
    """Read a whitening .npz written by `Whitening.save`; a file without a kind is PCA ('pw')."""
    path = Path(path)
    if not path.is_file():
        raise InputError(path, "whitening file not found", "fit one with `topobench vpr whiten`")
    try:
        with np.load(path, allow_pickle=False) as z:
            kind = str(z["kind"]) if "kind" in z.files else "pw"
            w = Whitening(mean=z["mean"], proj=z["proj"], base_id=str(z["base_id"]), kind=kind)
    except (KeyError, ValueError, OSError) as exc:
        raise InputError(path, f"not a whitening file: {exc}", "fit it again") from None
    if w.kind not in KINDS:
        raise InputError(path, f"unknown whitening kind {w.kind!r}", f"one of {', '.join(KINDS)}; fit it again")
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
    return Whitening(stored_transform(mean), stored_transform(proj), base_id)


def _pair_array(pairs: np.ndarray, n: int, what: str) -> np.ndarray:
    p = np.asarray(pairs, dtype=np.int64).reshape(-1, 2) if len(pairs) else np.zeros((0, 2), np.int64)
    if len(p) == 0:
        raise ValueError(f"supervised whitening needs {what} pairs, got none")
    if p.min() < 0 or p.max() >= n:
        raise ValueError(f"{what} pairs index descriptors outside 0…{n - 1}")
    return p


def pair_scatter(z: np.ndarray, pairs: np.ndarray) -> np.ndarray:
    """Mean of (z_i − z_j)(z_i − z_j)ᵀ over the pairs, as Zᵀ L Z / m with L the Laplacian of the pair
    graph: no (m, D) array of differences, so millions of pairs cost one sparse product."""
    n, m = len(z), len(pairs)
    adj = scipy.sparse.coo_matrix((np.ones(m), (pairs[:, 0], pairs[:, 1])), shape=(n, n)).tocsr()
    adj = adj + adj.T
    lap = scipy.sparse.diags(np.asarray(adj.sum(axis=1)).ravel()) - adj
    return (z.T @ (lap @ z)) / m


def _inv_sqrt(c: np.ndarray, floor: float = 1e-9) -> np.ndarray:
    """Symmetric C^{-1/2} of a positive semi-definite matrix (eigenvalues floored relative to the largest)."""
    vals, vecs = np.linalg.eigh(c)
    vals = np.maximum(vals, floor * vals.max())
    return (vecs / np.sqrt(vals)) @ vecs.T


def fit_supervised_whitening(desc: np.ndarray, pairs_same: np.ndarray, pairs_diff: np.ndarray, dim: int = 64,
                             base_id: str = "", shrinkage: float = 0.1, pre_dim: int | None = None) -> Whitening:
    """Learned whitening (Radenović, Tolias & Chum, TPAMI 2018) in closed form on (n, D) training
    descriptors and index pairs (m, 2) of the same place and of different places.

    Mean from the descriptors; C_S, the scatter of same-place differences, whitened away by C_S^{-1/2}
    (what matching pairs change, lighting and viewpoint, stops counting); then the rotation onto the
    principal axes of the whitened different-place differences, keeping the `dim` along which
    different places differ most. It works in the span of the centred descriptors, and C_S is
    shrunk by `shrinkage` towards their covariance so that directions few pairs sample are not
    blown up (0: the textbook transform; 1: whitening by the descriptor covariance). First it keeps
    only the `pre_dim` leading principal directions of the descriptors (None: 2·dim): with a few
    thousand same-place pairs, C_S of all 1280 dimensions is too noisy, and C_S^{-1/2} then favours
    directions the pairs happen not to vary along (on held-out rendered worlds, all of them gave
    recall@1 0.46 against 0.72 with 128, for EfficientNet-Lite0; benchmarks/vpr_quality.py)."""
    x = np.asarray(desc, dtype=np.float64)
    if x.ndim != 2:
        raise ValueError(f"descriptors must be (n, D), got shape {x.shape}")
    same, diff = _pair_array(pairs_same, len(x), "same-place"), _pair_array(pairs_diff, len(x), "different-place")
    if not 0.0 <= shrinkage <= 1.0:
        raise ValueError(f"shrinkage must lie in [0, 1], got {shrinkage}")
    mean = x.mean(axis=0)
    _, s, vt = np.linalg.svd(x - mean, full_matrices=False)
    basis = vt[s > s[0] * 1e-6].T if s.size and s[0] > 0 else vt[:0].T  # (D, r): the data's span
    basis = basis[:, :2 * dim if pre_dim is None else pre_dim]
    if basis.shape[1] < dim:
        raise ValueError(f"supervised whitening to {dim} dimensions needs descriptors spanning at least {dim}, "
                         f"they span {basis.shape[1]}")
    z = (x - mean) @ basis
    cov = (z.T @ z) / max(len(z) - 1, 1)
    c_s = (1.0 - shrinkage) * pair_scatter(z, same) + shrinkage * cov
    w = _inv_sqrt(c_s)
    vals, vecs = np.linalg.eigh(w @ pair_scatter(z, diff) @ w)  # = scatter of whitened differences
    rot = vecs[:, np.argsort(-vals, kind="stable")[:dim]]
    proj = basis @ (w @ rot)  # (D, dim)
    # Fix each output's sign (largest loading positive) so the same data give the same bytes.
    signs = np.sign(proj[np.argmax(np.abs(proj), axis=0), np.arange(dim)])
    return Whitening(stored_transform(mean), stored_transform(proj * signs), base_id, kind="lw")


def _wrap(angle: np.ndarray) -> np.ndarray:
    return np.arctan2(np.sin(angle), np.cos(angle))


def same_place_pairs(xy: np.ndarray, yaw: np.ndarray, condition: Sequence | None = None,
                     world: Sequence | None = None, near_m: float = 1.5, max_yaw_deg: float = 40.0,
                     far_m: float = 6.0) -> tuple[np.ndarray, np.ndarray]:
    """Labels from known poses: (same, different) index pairs i < j, each (m, 2).

    Same place: one world, positions within `near_m` and headings within `max_yaw_deg`, and
    (when `condition` is given) seen under different conditions, so a pair says what lighting
    and clutter change at one place. Different place: one world and more than `far_m` apart,
    or different worlds. Pairs in between are neither: too close to call unrelated."""
    xy = np.asarray(xy, dtype=np.float64)
    yaw = np.asarray(yaw, dtype=np.float64)
    n = len(xy)
    world_id = np.unique(np.asarray(world if world is not None else np.zeros(n)), return_inverse=True)[1]
    cond_id = np.unique(np.asarray(condition if condition is not None else np.arange(n)), return_inverse=True)[1]
    i, j = np.triu_indices(n, k=1)
    same_world = world_id[i] == world_id[j]
    dist = np.linalg.norm(xy[i] - xy[j], axis=1)
    turn = np.abs(_wrap(yaw[i] - yaw[j]))
    same = same_world & (dist <= near_m) & (turn <= np.radians(max_yaw_deg)) & (cond_id[i] != cond_id[j])
    diff = ~same_world | (dist > far_m)
    return np.stack([i[same], j[same]], axis=1), np.stack([i[diff], j[diff]], axis=1)


class WhitenedModel:
    """A model followed by its whitening; the id says both, so cached rows never mix."""

    def __init__(self, base: VPRModel, whitening: Whitening) -> None:
        if whitening.base_id and whitening.base_id != base.id:
            raise InputError(whitening.base_id, f"whitening was fitted for {whitening.base_id}, not {base.id}",
                             "fit it on this model's descriptors")
        self.base, self.whitening = base, whitening
        self.name = f"{base.name}+{whitening.tag}"
        self.id = f"{base.id}+{whitening.tag}-{whitening.digest}"
        self.dim = whitening.dim
        self.licence = base.licence

    def embed(self, images: Sequence[np.ndarray], batch: int = 16, progress: bool = False) -> np.ndarray:
        """Base descriptors, whitened and L2-normalised."""
        return self.whitening.apply(self.base.embed(images, batch, progress))
