"""The descriptor cache: one row per frame, reused by image hash, invalidated by a changed image."""

import shutil

import cv2
import numpy as np
import pytest

from topobench_sim.io.descriptors import read_descriptors
from topobench_sim.vpr import get_model
from topobench_sim.vpr.cache import embed_path, embed_traversal


class CountingModel:
    """The real seqslam descriptor, counting the images it is asked to embed."""

    def __init__(self):
        self.inner = get_model("seqslam")
        self.name, self.id, self.dim, self.licence = "seqslam", self.inner.id, self.inner.dim, "none"
        self.seen = 0

    def embed(self, images, batch=16, progress=False):
        self.seen += len(images)
        return self.inner.embed(images, batch, progress)


def test_rows_are_cached_and_only_changed_images_recomputed(example_split, tmp_path):
    split = tmp_path / "split"
    shutil.copytree(example_split, split)
    model = CountingModel()
    first = embed_path(model, split, progress=False)
    assert model.seen == 168 and {k: v.shape[0] for k, v in first.items()} == {
        "corridor-map": 60, "corridor-revisit": 60, "corridor-side": 48}
    again = embed_path(model, split, progress=False)
    assert model.seen == 168
    for k in first:
        np.testing.assert_array_equal(first[k], again[k])
    # Change one image: exactly that row is recomputed.
    img_path = split / "traversals" / "corridor-map" / "images" / "000005.png"
    cv2.imwrite(str(img_path), np.full((24, 32, 3), 90, np.uint8))
    changed = embed_traversal(model, split / "traversals" / "corridor-map", progress=False)
    assert model.seen == 169
    assert not np.allclose(changed[5], first["corridor-map"][5])
    np.testing.assert_array_equal(np.delete(changed, 5, 0), np.delete(first["corridor-map"], 5, 0))
    desc, hashes = read_descriptors(split, model.id, "corridor-map")
    assert desc.shape == (60, model.dim) and len(hashes) == 60


def test_lone_traversal_keeps_descriptors_beside_it(example_split, tmp_path):
    trav = tmp_path / "office" / "corridor-side"
    shutil.copytree(example_split / "traversals" / "corridor-side", trav)
    embed_traversal(get_model("ratslam"), trav, progress=False)
    assert (tmp_path / "office" / "descriptors" / "ratslam-60x10" / "corridor-side.npy").is_file()


def test_images_decoded_ahead_give_the_rows_of_one_call_and_a_bad_file_is_named(example_split, tmp_path):
    # The next batch is decoded in a thread while the model runs: the rows are those of embedding every
    # image at once, batch for batch, and an unreadable image stops it with the file's name.
    from topobench_sim.errors import InputError
    from topobench_sim.io.traversal import read_frames
    from topobench_sim.vpr.images import load_rgb

    trav = tmp_path / "corridor-map"
    shutil.copytree(example_split / "traversals" / "corridor-map", trav)
    model = CountingModel()
    calls = []
    model.embed = lambda imgs, batch=16, progress=False: calls.append(len(imgs)) or model.inner.embed(imgs, batch)
    images = [load_rgb(trav / f.image) for f in read_frames(trav / "frames.csv")]
    rows = embed_traversal(model, trav, batch=7, progress=False)
    assert calls == [7] * 8 + [4]  # 60 frames: eight full batches and a short one, in order
    np.testing.assert_array_equal(rows, model.inner.embed(images, 7))
    shutil.rmtree(tmp_path / "descriptors")
    (trav / "images" / "000033.png").write_bytes(b"not a png")
    with pytest.raises(InputError, match="000033.png"):
        embed_traversal(model, trav, batch=7, progress=False)
