"""PCA whitening: decorrelated unit-variance outputs, same bytes for the same data, safe ids."""

import numpy as np
import pytest

from topobench_sim.errors import InputError
from topobench_sim.vpr import WhitenedModel, fit_whitening, get_model, load_whitening


def test_whitened_training_data_has_identity_covariance():
    rng = np.random.default_rng(0)
    x = rng.normal(size=(500, 12)) @ rng.normal(size=(12, 12)) + 3.0
    w = fit_whitening(x, dim=6)
    z = (x - w.mean) @ w.proj
    np.testing.assert_allclose(np.cov(z.T), np.eye(6), atol=1e-3)
    np.testing.assert_allclose(np.linalg.norm(w.apply(x), axis=1), 1.0, atol=1e-5)


def test_same_data_same_transform_and_round_trip(tmp_path):
    rng = np.random.default_rng(1)
    x = rng.normal(size=(100, 8))
    a, b = fit_whitening(x, 4, "m"), fit_whitening(x.copy(), 4, "m")
    assert a.digest == b.digest
    a.save(tmp_path / "w.npz")
    c = load_whitening(tmp_path / "w.npz")
    assert c.digest == a.digest and c.base_id == "m"


def test_too_few_training_descriptors():
    with pytest.raises(ValueError, match="needs more than 64"):
        fit_whitening(np.zeros((10, 128)), 64)


def test_whitening_for_another_model_is_refused():
    w = fit_whitening(np.random.default_rng(0).normal(size=(50, 2048)), 8, base_id="other-model")
    with pytest.raises(InputError, match="fitted for other-model"):
        WhitenedModel(get_model("seqslam"), w)


def test_whitened_model_id_carries_the_transform():
    base = get_model("seqslam")
    w = fit_whitening(np.random.default_rng(0).normal(size=(50, base.dim)), 8, base.id)
    m = WhitenedModel(base, w)
    assert m.id == f"{base.id}+pw8-{w.digest}" and m.dim == 8
    out = m.embed([np.zeros((40, 60, 3), np.uint8) + 30, np.full((40, 60, 3), 200, np.uint8)])
    assert out.shape == (2, 8)


def test_corrupt_whitening_file(tmp_path):
    (tmp_path / "w.npz").write_bytes(b"junk")
    with pytest.raises(InputError, match="not a whitening file"):
        load_whitening(tmp_path / "w.npz")


# --- supervised ("learned") whitening and its labels -------------------------------------------

from topobench_sim.vpr.whitening import fit_supervised_whitening, pair_scatter, same_place_pairs  # noqa: E402


def _nuisance_world(places: int = 60, seed: int = 0):
    """Two views of each place: 4 dims say which place (σ 1, tiny view noise), 4 dims are a
    per-view nuisance such as lighting (σ 10), so PCA's top 4 directions are all nuisance."""
    rng = np.random.default_rng(seed)
    place = rng.normal(size=(places, 4))
    views = [np.hstack([place + 0.05 * rng.normal(size=(places, 4)), 10.0 * rng.normal(size=(places, 4))])
             for _ in range(2)]
    x = np.vstack(views)  # rows 0…places-1 view a, places…2·places-1 view b
    same = np.stack([np.arange(places), np.arange(places) + places], axis=1)
    i, j = np.triu_indices(2 * places, k=1)
    keep = (i % places) != (j % places)
    return x, same, np.stack([i[keep], j[keep]], axis=1)


def _recall_at_1(w, x, places):
    a, b = w.apply(x[:places]), w.apply(x[places:])
    return float(np.mean(np.argmax(a @ b.T, axis=1) == np.arange(places)))


def test_supervised_whitening_separates_places_that_pca_whitening_cannot():
    x, same, diff = _nuisance_world()
    lw = fit_supervised_whitening(x, same, diff, dim=4, base_id="m")
    pw = fit_whitening(x, dim=4, base_id="m")
    z_lw, z_pw = lw.apply(x), pw.apply(x)
    s_lw = np.sum(z_lw[same[:, 0]] * z_lw[same[:, 1]], axis=1)
    d_lw = np.sum(z_lw[diff[:, 0]] * z_lw[diff[:, 1]], axis=1)
    s_pw = np.sum(z_pw[same[:, 0]] * z_pw[same[:, 1]], axis=1)
    d_pw = np.sum(z_pw[diff[:, 0]] * z_pw[diff[:, 1]], axis=1)
    assert s_lw.mean() > 0.95 and abs(d_lw.mean()) < 0.1       # same place ≈ 1, unrelated ≈ 0
    assert abs(s_pw.mean() - d_pw.mean()) < 0.1                 # PCA kept only the nuisance
    assert _recall_at_1(lw, x, 60) > 0.95 and _recall_at_1(pw, x, 60) < 0.2
    assert lw.kind == "lw" and lw.proj.shape == (8, 4)


def test_supervised_whitening_without_shrinkage_is_the_closed_form():
    # Full dimension, no shrinkage: same-place differences come out with identity scatter and
    # different-place differences with a diagonal one in descending order (Radenović et al.).
    rng = np.random.default_rng(4)
    x, same, diff = _nuisance_world(places=40, seed=4)
    x = x @ rng.normal(size=(8, 8))  # mix the axes so nothing is aligned by construction
    w = fit_supervised_whitening(x, same, diff, dim=8, shrinkage=0.0)
    z = (x - w.mean) @ w.proj
    # 5e-3: the stored transform keeps 16 significant bits (STORED_BITS), amplified by the mixed axes.
    np.testing.assert_allclose(pair_scatter(z.astype(np.float64), same), np.eye(8), atol=5e-3)
    c_d = pair_scatter(z.astype(np.float64), diff)
    np.testing.assert_allclose(c_d, np.diag(np.diag(c_d)), atol=1e-2 * c_d.max())
    assert np.all(np.diff(np.diag(c_d)) <= 1e-6 * c_d.max())


def test_pair_scatter_is_the_mean_outer_product_of_differences():
    rng = np.random.default_rng(2)
    z = rng.normal(size=(7, 3))
    pairs = np.array([[0, 1], [2, 5], [6, 3], [1, 0], [4, 4]])
    d = z[pairs[:, 0]] - z[pairs[:, 1]]
    np.testing.assert_allclose(pair_scatter(z, pairs), d.T @ d / len(pairs), atol=1e-12)


def test_supervised_whitening_same_input_same_bytes(tmp_path):
    x, same, diff = _nuisance_world(seed=3)
    a = fit_supervised_whitening(x, same, diff, 4, "m")
    b = fit_supervised_whitening(x.copy(), same.copy(), diff.copy(), 4, "m")
    a.save(tmp_path / "a.npz")
    b.save(tmp_path / "b.npz")
    assert (tmp_path / "a.npz").read_bytes() == (tmp_path / "b.npz").read_bytes()
    assert a.digest == b.digest


def test_kind_round_trips_and_names_the_model(tmp_path):
    base = get_model("seqslam")
    rng = np.random.default_rng(5)
    x = rng.normal(size=(60, base.dim))
    same = np.stack([np.arange(30), np.arange(30, 60)], axis=1)
    diff = np.stack([np.arange(30), (np.arange(30) + 1) % 30], axis=1)
    lw = fit_supervised_whitening(x, same, diff, 8, base.id)
    lw.save(tmp_path / "lw.npz")
    back = load_whitening(tmp_path / "lw.npz")
    assert back.kind == "lw" and back.digest == lw.digest and back.base_id == base.id
    assert WhitenedModel(base, back).id == f"{base.id}+lw8-{lw.digest}"
    assert WhitenedModel(base, back).name == "seqslam+lw8"


def test_pca_file_keeps_its_old_bytes_and_old_files_load_as_pw(tmp_path):
    import io

    w = fit_whitening(np.random.default_rng(6).normal(size=(40, 6)), 3, "m")
    w.save(tmp_path / "w.npz")
    with np.load(tmp_path / "w.npz") as z:
        assert sorted(z.files) == ["base_id", "mean", "proj"]  # no kind: pinned manifests still match
    buf = io.BytesIO()  # a file as written before kinds existed
    np.savez(buf, mean=w.mean, proj=w.proj, base_id=np.array("m"))
    assert buf.getvalue() == (tmp_path / "w.npz").read_bytes()
    assert load_whitening(tmp_path / "w.npz").kind == "pw"


def test_unknown_kind_is_refused(tmp_path):
    w = fit_whitening(np.random.default_rng(6).normal(size=(40, 6)), 3, "m")
    np.savez(tmp_path / "w.npz", mean=w.mean, proj=w.proj, base_id=np.array("m"), kind=np.array("zz"))
    with pytest.raises(InputError, match="unknown whitening kind"):
        load_whitening(tmp_path / "w.npz")


def test_supervised_whitening_needs_pairs_in_range():
    x = np.random.default_rng(0).normal(size=(20, 4))
    with pytest.raises(ValueError, match="same-place pairs"):
        fit_supervised_whitening(x, np.zeros((0, 2), int), np.array([[0, 1]]), 2)
    with pytest.raises(ValueError, match="outside"):
        fit_supervised_whitening(x, np.array([[0, 20]]), np.array([[0, 1]]), 2)
    with pytest.raises(ValueError, match="spanning at least 8"):
        fit_supervised_whitening(x, np.array([[0, 1]]), np.array([[0, 2]]), 8)


def test_same_place_pairs_from_hand_built_poses():
    deg = np.radians
    xy = np.array([[0, 0], [1.0, 0], [0.5, 0], [10, 0], [0.2, 0], [0, 0], [3, 0], [0.3, 0.1]])
    yaw = deg(np.array([0, 10, 90, 0, 0, 0, 0, 179.0]))
    cond = ["day", "dusk", "dusk", "dusk", "day", "dusk", "dusk", "night"]
    world = ["a", "a", "a", "a", "a", "b", "a", "a"]
    xy = np.vstack([xy, [[0.3, -0.1]]])
    yaw = np.append(yaw, deg(-179.0))
    cond.append("day")
    world.append("a")
    same, diff = same_place_pairs(xy, yaw, cond, world, near_m=1.5, max_yaw_deg=40.0, far_m=6.0)
    # 0–1: 1 m, 10°, day/dusk. 1–4: 0.8 m, 10°. 7–8: headings 179° and −179° are 2° apart.
    # Not: 0–2 (90°), 0–4 (same condition), 0–5 (other world), 0–6 (3 m), 0–7 (179°).
    assert same.tolist() == [[0, 1], [1, 4], [7, 8]]
    diff_set = {tuple(p) for p in diff.tolist()}
    assert {(0, 3), (1, 3), (2, 3), (3, 4), (0, 5), (5, 6), (3, 7)} <= diff_set
    assert not diff_set & {(0, 1), (0, 2), (0, 6), (1, 4), (2, 6)}  # near, or 1.5–6 m: neither
    assert all(i < j for i, j in same.tolist() + diff.tolist())


def test_same_place_pairs_without_conditions_or_worlds():
    same, diff = same_place_pairs(np.array([[0, 0], [0.5, 0], [9, 0]]), np.zeros(3))
    assert same.tolist() == [[0, 1]] and diff.tolist() == [[0, 2], [1, 2]]


def test_supervised_whitening_stays_in_the_leading_principal_directions():
    # pre_dim = dim: the same subspace as PCA whitening to dim, only rotated and rescaled in it.
    x, same, diff = _nuisance_world(seed=7)
    lw = fit_supervised_whitening(x, same, diff, dim=3, pre_dim=3)
    pw = fit_whitening(x, dim=3)
    q_pw, _ = np.linalg.qr(pw.proj.astype(np.float64))
    residual = lw.proj - q_pw @ (q_pw.T @ lw.proj)
    assert np.abs(residual).max() < 1e-4 * np.abs(lw.proj).max()


def test_a_refit_whose_float64_svd_differs_in_the_last_bits_stores_the_same_transform():
    # Another host's BLAS kernels move the float64 fit by ~1e-13 relative: the stored transform (16
    # significant bits) and so the whitened model's id are the same; a real change of the data is not.
    from topobench_sim.vpr.whitening import STORED_BITS, stored_transform

    rng = np.random.default_rng(3)
    x = rng.standard_normal((200, 24))
    a = fit_whitening(x, 8, "m")
    b = fit_whitening(x * (1 + 1e-13 * rng.choice([-1.0, 1.0], x.shape)), 8, "m")
    assert a.digest == b.digest and np.array_equal(a.proj, b.proj)
    assert fit_whitening(x * (1 + 1e-3 * rng.standard_normal(x.shape)), 8, "m").digest != a.digest
    # Steps of 2^-16 of the power of two above the value: 1 + 2^-15 is kept, 2^-18 on top of it is not.
    v = np.array([1.0 + 2.0 ** -15 + 2.0 ** -18, -3.0 + 2.0 ** -20, 1e-9])
    r = stored_transform(v)
    assert r.dtype == np.float32 and r[0] == np.float32(1.0 + 2.0 ** -15) and r[1] == -3.0
    assert abs(r[2] - 1e-9) <= 1e-9 * 2.0 ** -STORED_BITS


def test_a_whitening_fitted_on_few_frames_keeps_a_quarter_of_their_number(tmp_path):
    # 64 dimensions on the corridor's 111 map frames was degenerate (recall 0.40 against 0.51 at 32;
    # docs/vpr.md): a whitening keeps at most frames/4 dimensions.
    from tests.vpr.test_vlad import _write_traversal
    from topobench_sim.vpr.split_models import whitened_model, whitening_dim

    assert [whitening_dim(64, n) for n in (111, 256, 1000, 3)] == [27, 64, 64, 2]
    _write_traversal(tmp_path / "t", 40)
    model = whitened_model(get_model("seqslam"), [tmp_path / "t"], 64, tmp_path / "w.npz", progress=False)
    assert model.whitening.dim == 10 and model.id.endswith(f"+pw10-{model.whitening.digest}")
