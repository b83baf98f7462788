"""FAB-MAP and RatSLAM on small real inputs made here: drawn images, odometry around a loop."""

import cv2
import numpy as np
import pytest

from topobench_sim.mappers import FabMap, RatSLAM, default_taus
from topobench_sim.mappers.fabmap import ChowLiuModel, hamming, sequential_vocabulary

from .conftest import make_view


def drawn(seed: int, kind: str = "shapes", size=(96, 128)) -> np.ndarray:
    """An image of random shapes (corners for ORB) or of random stripes (a different family of words)."""
    rng = np.random.default_rng(seed)
    img = np.full((*size, 3), 128, np.uint8)
    for _ in range(40):
        c = tuple(int(v) for v in rng.integers(0, 256, 3))
        x, y = int(rng.integers(0, size[1])), int(rng.integers(0, size[0]))
        if kind == "shapes":
            w, h = int(rng.integers(6, 24)), int(rng.integers(6, 24))
            cv2.rectangle(img, (x, y), (x + w, y + h), c, -1)
        else:
            cv2.line(img, (x, 0), (int(rng.integers(0, size[1])), size[0]), c, int(rng.integers(1, 4)))
    return img


def test_vocabulary_centres_are_far_apart_and_cover_the_data():
    rng = np.random.default_rng(0)
    centres = rng.integers(0, 256, (5, 32), dtype=np.uint8)
    noisy = []
    for c in centres:
        for _ in range(40):
            bits = np.unpackbits(c)
            flip = rng.random(256) < 0.05
            noisy.append(np.packbits(bits ^ flip))
    vocab = sequential_vocabulary(np.array(noisy), radius=60)
    assert len(vocab) == 5
    assert hamming(vocab, centres).min(axis=1).max() <= 20


def test_chow_liu_tree_links_words_that_co_occur():
    rng = np.random.default_rng(1)
    a = rng.random(400) < 0.5
    z = np.stack([a, a ^ (rng.random(400) < 0.05), rng.random(400) < 0.5, rng.random(400) < 0.5], axis=1)
    model = ChowLiuModel.fit(z)
    assert model.parent[1] == 0 or model.parent[0] == 1
    assert model.cond[1, 1] > 0.8 or model.cond[0, 1] > 0.8


@pytest.fixture(scope="module")
def fabmap_view():
    train = [drawn(100 + i) for i in range(20)]
    places = [drawn(i) for i in range(12)]
    return train, places


def _fab_view(train, map_imgs, test_imgs):
    images = list(map_imgs) + list(test_imgs)
    fm = FabMap()
    model = fm.train(train)
    view = make_view(np.eye(len(map_imgs), 8 + len(images))[:, :], np.eye(len(test_imgs), 8 + len(images)),
                     images=images)
    fm._cache[()] = model
    return fm, view


def test_fabmap_recognises_a_revisit(fabmap_view):
    train, places = fabmap_view
    fm, view = _fab_view(train, places, [places[7]])
    assert fm.run(view, np.array([0.5])).pred[0] == 7


def test_fabmap_says_new_place_on_unseen_words(fabmap_view):
    train, places = fabmap_view
    fm, view = _fab_view(train + [drawn(300 + i, "lines") for i in range(5)], places, [drawn(999, "lines")])
    out = fm.run(view, np.array([0.1, 0.5]))
    assert out.pred.tolist() == [-1, -1]


def test_fabmap_one_pass_equals_per_tau(fabmap_view):
    train, places = fabmap_view
    fm, view = _fab_view(train, places, [places[3], places[4], drawn(500)])
    taus = default_taus(fm, 21)
    full = fm.run(view, taus).pred
    assert full.tolist() == [fm.run(view, np.array([t])).pred[0] for t in taus]


def _loop_world(n_map=16, n_test=6, noise=0.02, seed=0):
    """A square loop of n_map keyframes 1 m apart, each with its own image; the test drives the loop
    again from the start, seeing the same places (with a little noise)."""
    rng = np.random.default_rng(seed)
    imgs = [drawn(40 + i, "shapes", (48, 64)) for i in range(n_map)]
    tests = [np.clip(imgs[i].astype(int) + rng.integers(-6, 7, imgs[i].shape), 0, 255).astype(np.uint8)
             for i in range(n_test)]
    odo = np.zeros((n_map + n_test, 3))
    for k in range(1, n_map + n_test):
        turn = np.pi / 2 if (k % 4 == 0) else 0.0
        odo[k] = (1.0 + rng.normal(0, noise), 0.0, turn + rng.normal(0, noise))
    desc = np.eye(n_map + n_test, 64)
    return make_view(desc[:n_map], desc[n_map:], odometry=odo, images=imgs + tests)


def test_ratslam_relocalises_after_a_loop_with_odometry():
    view = _loop_world()
    out = RatSLAM().run(view, np.array([0.0, 0.08]))
    assert out.pred[0] == -1          # nothing can match at a zero error threshold: all new
    assert abs(out.pred[1] - 5) <= 1  # the last test keyframe sees map keyframe 5 again
    nodes, edges = out.graphs[1]
    assert len(edges) >= view.n_map   # experiences linked along the loop, and back onto it


def test_ratslam_one_pass_equals_per_tau():
    view = _loop_world(seed=1)
    mapper = RatSLAM()
    taus = default_taus(mapper, 21)
    full = mapper.run(view, taus).pred
    fresh = [RatSLAM().run(view, np.array([t])).pred[0] for t in taus]
    assert full.tolist() == fresh
