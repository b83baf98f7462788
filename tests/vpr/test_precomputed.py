"""Bring your own descriptors: `.npy` files computed elsewhere give the same similarities as the model
they were computed with, for typing and for the learned baselines; a stale or short file is refused."""

import json
import shutil

import numpy as np
import pytest

from topobench_sim.errors import InputError
from topobench_sim.io.descriptors import descriptor_paths
from topobench_sim.io.results import load_predictions
from topobench_sim.vpr import get_model
from topobench_sim.vpr.cache import embed_path

from tests.conftest import topobench as run

NAMES = ("corridor-map", "corridor-revisit", "corridor-side")


@pytest.fixture
def exported(example_split, tmp_path):
    """The example split's SeqSLAM descriptors, written out as a folder of .npy files (as another tool would)."""
    split = tmp_path / "split"
    shutil.copytree(example_split, split)
    model = get_model("seqslam")
    desc = embed_path(model, split, progress=False)
    folder = tmp_path / "seqslam-npy"
    folder.mkdir()
    for n in NAMES:
        arr, idx = descriptor_paths(split, model.id, n)
        shutil.copy(arr, folder / f"{n}.npy")
        shutil.copy(idx, folder / f"{n}.index.json")
    return split, folder, desc


def test_npy_descriptors_give_the_model_s_own_similarities(exported):
    split, folder, desc = exported
    mine = embed_path(get_model(f"npy:{folder}"), split, progress=False)
    for n in NAMES:
        assert np.array_equal(mine[n] @ mine["corridor-map"].T, desc[n] @ desc["corridor-map"].T)
    # Rows at any scale (another tool may not normalise) are normalised on reading.
    np.save(folder / "corridor-map.npy", np.load(folder / "corridor-map.npy").astype(np.float64) * 3.0)
    scaled = get_model(f"npy:{folder}").rows("corridor-map", _hashes(split, "corridor-map"))
    np.testing.assert_allclose(scaled, desc["corridor-map"], atol=1e-6)


def _hashes(split, name):
    return json.loads(descriptor_paths(split, get_model("seqslam").id, name)[1].read_text())["image_sha256"]


def test_the_learned_baselines_run_on_them_as_on_the_model(exported, tmp_path):
    split, folder, _ = exported
    a = run("evaluate", split, "--mappers", "gm,pbu", "--model", "seqslam", "--out", tmp_path / "a", "--quiet")
    b = run("evaluate", split, "--mappers", "gm,pbu", "--model", f"npy:{folder}", "--out", tmp_path / "b", "--quiet")
    assert a.returncode == 0 and b.returncode == 0, a.stderr + b.stderr
    for m in ("gm", "pbu"):
        assert np.array_equal(load_predictions(tmp_path / "a", m).pred, load_predictions(tmp_path / "b", m).pred)


def test_a_file_that_does_not_fit_the_traversal_is_one_line(exported):
    split, folder, _ = exported
    np.save(folder / "corridor-side.npy", np.ones((3, 2048), np.float32))
    with pytest.raises(InputError, match="3 rows of dimension 2048 for 48 frames"):
        embed_path(get_model(f"npy:{folder}"), split / "traversals" / "corridor-side", progress=False)
    index = json.loads((folder / "corridor-map.index.json").read_text())
    index["image_sha256"][5] = "0" * 64
    (folder / "corridor-map.index.json").write_text(json.dumps(index))
    with pytest.raises(InputError, match="row 5: the image hash differs"):
        get_model(f"npy:{folder}").rows("corridor-map", _hashes(split, "corridor-map"))
    with pytest.raises(InputError, match="no <traversal>.npy descriptor files"):
        get_model(f"npy:{folder / 'nowhere'}")


def test_descriptors_narrower_than_the_whitening_are_whitened_to_their_own_width(exported, tmp_path):
    split, folder, _ = exported
    for n in NAMES:  # another tool's 8-d descriptors
        np.save(folder / f"{n}.npy", np.load(folder / f"{n}.npy")[:, :8])
    r = run("evaluate", split, "--mappers", "gm", "--model", f"npy:{folder}", "--out", tmp_path / "run", "--quiet")
    assert r.returncode == 0, r.stderr


def test_a_split_rebuilt_in_its_folder_is_whitened_afresh(example_split, tmp_path, monkeypatch):
    import cv2

    from topobench_sim.io.traversal import read_frames
    from topobench_sim.vpr.split_models import prepare_split_model

    monkeypatch.setenv("TOPOBENCH_CACHE", str(tmp_path / "cache"))
    split = tmp_path / "split"
    shutil.copytree(example_split, split)
    first, _ = prepare_split_model(split, "seqslam", progress=False)
    assert prepare_split_model(split, "seqslam", progress=False)[0] == first  # unchanged: the cached whitening
    # The same folder with other images on the traversals the whitening is fitted on (the example split
    # has no training traversals, so its map): mirrored frames.
    map_dir = split / "traversals" / "corridor-map"
    for f in read_frames(map_dir / "frames.csv"):
        cv2.imwrite(str(map_dir / f.image), cv2.flip(cv2.imread(str(map_dir / f.image)), 1))
    second, _ = prepare_split_model(split, "seqslam", progress=False)
    assert second != first
