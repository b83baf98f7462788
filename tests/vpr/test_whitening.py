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
