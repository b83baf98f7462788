"""Products that give the same bits on any CPU (topobench_sim.exact): each against a brute-force sum in
the same order, one Python float at a time, and against numpy's BLAS to rounding."""

import numpy as np

import topobench_sim.exact as exact


def _brute(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    b2 = b[:, None] if b.ndim == 1 else b
    rows = a.reshape(-1, a.shape[-1])
    out = np.empty((len(rows), b2.shape[1]), a.dtype)
    for i, row in enumerate(rows):
        for j in range(b2.shape[1]):
            s = row[0] * b2[0, j]
            for k in range(1, len(row)):
                s = s + row[k] * b2[k, j]  # numpy scalars: rounded to the dtype after every step
            out[i, j] = s
    return out.reshape(a.shape[:-1] + (() if b.ndim == 1 else (b2.shape[1],)))


def test_matmul_is_the_fixed_order_sum_bit_for_bit_and_blas_to_rounding():
    rng = np.random.default_rng(3)
    for dtype in (np.float64, np.float32):
        for a_shape, b_shape in (((50, 3), (3, 3)), ((7, 4, 2), (2, 2)), ((3, 3), (3, 3)), ((40, 3), (3,)), ((9, 4), (4, 3))):
            a, b = rng.normal(size=a_shape).astype(dtype), rng.normal(size=b_shape).astype(dtype)
            got = exact.matmul(a, b)
            assert got.dtype == dtype and got.shape == (a @ b).shape
            assert np.array_equal(got, _brute(a, b))
            assert np.allclose(got, a @ b, rtol=1e-5 if dtype == np.float32 else 1e-12, atol=1e-6)


def test_inv3_inverts():
    rng = np.random.default_rng(4)
    for _ in range(20):
        m = rng.normal(size=(3, 3))
        assert np.allclose(exact.inv3(m) @ m, np.eye(3), atol=1e-9)
        assert np.allclose(exact.inv3(m), np.linalg.inv(m), atol=1e-9)
    scale = np.diag([0.5, 2.0, 1.25])
    assert np.array_equal(exact.inv3(scale), np.diag([2.0, 0.5, 0.8]))


def test_det_rigid_inverse_norm_and_convolve_agree_with_numpy():
    rng = np.random.default_rng(5)
    m = rng.normal(size=(3, 3))
    assert np.isclose(exact.det3(m), np.linalg.det(m))
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    pose = np.eye(4)
    pose[:3, :3], pose[:3, 3] = q, rng.normal(size=3)
    assert np.allclose(exact.rigid_inverse(pose) @ pose, np.eye(4), atol=1e-12)
    x = rng.normal(size=50)
    assert np.isclose(exact.norm(x), np.linalg.norm(x)) and exact.norm(np.zeros(0)) == 0.0
    assert exact.norm(x) == float(np.sqrt(sum(float(v) * float(v) for v in x)))  # first to last, in float64
    a, k = rng.normal(size=40), rng.normal(size=7)
    for mode in ("full", "valid"):
        got = exact.convolve(a, k, mode)
        assert got.shape == np.convolve(a, k, mode).shape and np.allclose(got, np.convolve(a, k, mode), atol=1e-12)
    # each output the sum over the kernel first to last, one float at a time
    assert exact.convolve(a, k, "valid")[3] == _brute(a[3:10][None], k[::-1].copy())[0]
