"""Products whose every bit is the same on any CPU, for the geometry, light and poses that become pixels.

numpy hands `@` and `linalg` to BLAS and LAPACK, whose kernels OpenBLAS picks for the processor at
run time: on an AMD EPYC (its Haswell kernels) the full benchmark's furniture and light came out a
last bit away from an Intel Xeon's (SkylakeX kernels), and 1–7 frames of 20 traversals rendered
other pixels (docs/protocol.md, "Reproducing a split"). These work with elementwise multiplies and
adds in a fixed order — each rounded as IEEE 754 says; numpy neither fuses nor reorders them — so
the same inputs give the same bits on any host. For the small inner dimensions of geometry (2–4) they
cost no more than BLAS."""

import numpy as np


def matmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """`a @ b` for `a` (..., K) and `b` (K,) or (K, N), summed over k = 0, 1, … in that order."""
    a, b = np.asarray(a), np.asarray(b)
    if a.shape[-1] != b.shape[0] or b.ndim > 2:
        raise ValueError(f"matmul: shapes {a.shape} and {b.shape} do not chain")
    col = (lambda k: a[..., k]) if b.ndim == 1 else (lambda k: a[..., k, None])  # a's k-th column, shaped to b[k]
    out = col(0) * b[0]
    for k in range(1, b.shape[0]):
        out = out + col(k) * b[k]
    return out


def det3(m: np.ndarray) -> float:
    """The determinant of a 3×3 matrix, r0 · (r1 × r2)."""
    r0, r1, r2 = np.asarray(m, float)
    c = np.cross(r1, r2)
    return float(r0[0] * c[0] + r0[1] * c[1] + r0[2] * c[2])


def inv3(m: np.ndarray) -> np.ndarray:
    """The inverse of a 3×3 matrix, from its rows' cross products (the adjugate) over its determinant."""
    r0, r1, r2 = np.asarray(m, float)
    adj = np.stack([np.cross(r1, r2), np.cross(r2, r0), np.cross(r0, r1)], axis=1)
    return adj / det3(m)


def rigid_inverse(pose: np.ndarray) -> np.ndarray:
    """The inverse of a 4×4 rigid transform (rotation R, translation t): Rᵀ and −Rᵀt."""
    pose = np.asarray(pose, float)
    rt = pose[:3, :3].T
    out = np.eye(4)
    out[:3, :3] = rt
    out[:3, 3] = -matmul(rt, pose[:3, 3])
    return out


def norm(x: np.ndarray) -> float:
    """The Euclidean length of a vector, its squares summed first to last."""
    x = np.asarray(x, float).ravel()
    return float(np.sqrt(np.add.accumulate(x * x)[-1])) if len(x) else 0.0


def convolve(a: np.ndarray, v: np.ndarray, mode: str = "full") -> np.ndarray:
    """`np.convolve(a, v, mode)` for mode "full" or "valid", each output a sum over v in a fixed order."""
    a, w = np.asarray(a, float), np.asarray(v, float)[::-1]
    if mode == "full":
        a = np.pad(a, len(w) - 1)
    elif mode != "valid":
        raise ValueError(f"convolve: mode {mode!r} (full or valid)")
    n = len(a) - len(w) + 1
    out = a[:n] * w[0]
    for k in range(1, len(w)):
        out = out + a[k:k + n] * w[k]
    return out
