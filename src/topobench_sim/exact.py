"""Products whose every bit is the same on any CPU, for the geometry and light that become pixels.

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
    if b.ndim == 1:
        out = a[..., 0] * b[0]
        for k in range(1, len(b)):
            out = out + a[..., k] * b[k]
        return out
    out = a[..., 0, None] * b[0]
    for k in range(1, b.shape[0]):
        out = out + a[..., k, None] * b[k]
    return out


def inv3(m: np.ndarray) -> np.ndarray:
    """The inverse of a 3×3 matrix, from its rows' cross products (the adjugate) over its determinant."""
    r0, r1, r2 = np.asarray(m, float)
    adj = np.stack([np.cross(r1, r2), np.cross(r2, r0), np.cross(r0, r1)], axis=1)
    det = r0[0] * adj[0, 0] + r0[1] * adj[1, 0] + r0[2] * adj[2, 0]
    return adj / det
