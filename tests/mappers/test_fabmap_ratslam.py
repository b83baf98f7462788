"""FAB-MAP and RatSLAM on small real inputs made here: drawn images, odometry around a loop."""

from dataclasses import replace

import cv2
import numpy as np
import pytest

from topobench_sim.errors import InputError
from topobench_sim.mappers import FabMap, RatSLAM, default_taus
from topobench_sim.mappers.fabmap import (ChowLiuModel, Codebook, codebook_bytes, codebook_from_bytes, hamming,
                                          sequential_vocabulary)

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
    fm = replace(fm, codebook=Codebook(*fm.train(train), digest=f"test-{len(train)}"))
    view = make_view(np.eye(len(map_imgs), 8 + len(images))[:, :], np.eye(len(test_imgs), 8 + len(images)),
                     images=images)
    return fm, view


def test_fabmap_recognises_a_revisit(fabmap_view):
    train, places = fabmap_view
    fm, view = _fab_view(train, places, [places[7]])
    assert fm.run(view, np.array([0.5])).pred[0] == 7


def test_fabmap_default_codebook_recognises_a_revisit(fabmap_view):
    # A split without training traversals: fit(None) loads the shipped codebook (learned on rendered
    # training worlds, verified against its manifest), which still tells these drawings apart.
    _, places = fabmap_view
    fm = FabMap().fit(None)
    assert fm.codebook.digest.startswith("default-") and 100 <= len(fm.codebook.vocab) <= 1500
    assert FabMap().fit(None).codebook is fm.codebook  # loaded once
    view = make_view(np.eye(12, 40), np.eye(2, 40), images=places + [places[7], places[2]])
    assert fm.run(view, np.array([0.5])).per_frame[0].tolist() == [7, 2]


def test_fabmap_default_codebook_is_for_its_own_word_radius():
    with pytest.raises(InputError, match="radius"):
        FabMap(radius=60).fit(None)


def test_codebook_file_bytes_are_deterministic_and_round_trip(fabmap_view):
    train, _ = fabmap_view
    fm = FabMap()
    cb = Codebook(*fm.train(train), digest="t")
    meta = {"radius": fm.radius, "images": len(train)}
    data = codebook_bytes(cb, meta)
    assert data == codebook_bytes(Codebook(*fm.train(train), digest="t"), meta)
    back, meta_back = codebook_from_bytes(data, "t")
    assert meta_back == meta
    np.testing.assert_array_equal(back.vocab, cb.vocab)
    np.testing.assert_array_equal(back.train_z, cb.train_z)
    np.testing.assert_array_equal(back.model.parent, cb.model.parent)
    np.testing.assert_array_equal(back.model.cond, cb.model.cond)


def _overlay(img: np.ndarray, n: int, seed: int) -> np.ndarray:
    """The same drawing with n more rectangles on it (something moved or was added)."""
    rng = np.random.default_rng(seed)
    img = img.copy()
    for _ in range(n):
        c = tuple(int(v) for v in rng.integers(0, 256, 3))
        x, y = int(rng.integers(0, img.shape[1])), int(rng.integers(0, img.shape[0]))
        w, h = int(rng.integers(6, 24)), int(rng.integers(6, 24))
        cv2.rectangle(img, (x, y), (x + w, y + h), c, -1)
    return img


def test_fabmap_location_prior_keeps_a_revisit_on_track(fabmap_view):
    # The robot revisits places 3, 4, 5 and then sees place 6, which has changed since it was mapped
    # (6 new rectangles); place 10 elsewhere is a look-alike of what it sees, closer in appearance
    # (3 new rectangles). A flat prior jumps to the look-alike; the location prior, which expects the
    # next place, stays on track; a prior that expects the robot to move backwards does not. The
    # codebook is learned here, so the test does not hang on the shipped one's words; τ is low, so
    # every keyframe's best place is emitted.
    train, places = fabmap_view
    fm, _ = _fab_view(train, places, [])
    places = list(places)
    seen = places[6]
    places[6], places[10] = _overlay(seen, 6, 77), _overlay(seen, 3, 78)
    view = make_view(np.eye(12, 40), np.eye(4, 40), images=places + [places[3], places[4], places[5], seen])
    tau = np.array([0.05])
    assert replace(fm, motion=()).run(view, tau).per_frame[0].tolist() == [3, 4, 5, 10]
    assert fm.run(view, tau).per_frame[0].tolist() == [3, 4, 5, 6]
    assert replace(fm, motion=(1.0, 0, 0, 0, 0, 0)).run(view, tau).per_frame[0].tolist()[3] != 6


def test_fabmap_says_new_place_on_unseen_words(fabmap_view):
    train, places = fabmap_view
    fm, view = _fab_view(train + [drawn(300 + i, "lines") for i in range(5)], places, [drawn(999, "lines")])
    out = fm.run(view, np.array([0.1, 0.5]))
    assert out.pred.tolist() == [-1, -1]


def test_fabmap_one_pass_equals_per_tau(fabmap_view):
    train, places = fabmap_view
    fm, view = _fab_view(train, places, [places[3], places[4], drawn(500)])
    loop = make_view(np.eye(9, 40), np.eye(3, 40), np.eye(3, 40), images=places + [places[9], places[10], drawn(501)])
    for v in (view, loop):
        for mapper in (fm, replace(fm, motion=())):
            taus = default_taus(mapper, 21)
            full = mapper.run(v, taus).pred
            assert full.tolist() == [mapper.run(v, np.array([t])).pred[0] for t in taus]


def _loop_world(n_map=16, n_test=6, noise=0.02, seed=0, n_inter=0):
    """A square loop of n_map keyframes 1 m apart, each with its own image; the test drives the loop
    again from the start, seeing the same places (with a little noise). With n_inter, the loop variant:
    the robot first drives n_inter keyframes through new places (joining the map), then the test."""
    rng = np.random.default_rng(seed)
    imgs = [drawn(40 + i, "shapes", (48, 64)) for i in range(n_map)]
    inter = [drawn(900 + 7 * seed + i, "shapes", (48, 64)) for i in range(n_inter)]
    tests = [np.clip(imgs[i].astype(int) + rng.integers(-6, 7, imgs[i].shape), 0, 255).astype(np.uint8)
             for i in range(n_test)]
    total = n_map + n_inter + n_test
    odo = np.zeros((total, 3))
    for k in range(1, total):
        turn = np.pi / 2 if (k % 4 == 0) else 0.0
        odo[k] = (1.0 + rng.normal(0, noise), 0.0, turn + rng.normal(0, noise))
    if n_inter:
        odo[n_map] = 0.0  # the intermediate stretch starts another traversal
    desc = np.eye(total, 64)
    return make_view(desc[:n_map], desc[n_map + n_inter:], desc[n_map:n_map + n_inter] if n_inter else None,
                     odometry=odo, images=imgs + inter + tests)


def test_ratslam_relocalises_after_a_loop_with_odometry():
    view = _loop_world()
    out = RatSLAM().run(view, np.array([-0.08, 0.0]))  # τ = −(largest template error accepted)
    assert out.pred[1] == -1          # nothing can match at a zero error threshold: all new
    assert abs(out.pred[0] - 5) <= 1  # the last test keyframe sees map keyframe 5 again
    nodes, edges = out.graphs[0]
    assert len(edges) >= view.n_map   # experiences linked along the loop, and back onto it


def test_ratslam_one_pass_equals_per_tau():
    # The grouped pass answers every threshold as a run with that threshold alone: predictions, the
    # localization after every test keyframe and the experience graph (kidnapped and loop variants).
    mapper = RatSLAM()
    taus = default_taus(mapper, 21)
    for view in (_loop_world(seed=1), _loop_world(seed=2, n_inter=5, noise=0.05)):
        full = mapper.run(view, taus)
        for i, t in enumerate(taus):
            one = RatSLAM().run(view, np.array([t]))
            assert one.pred[0] == full.pred[i]
            assert one.per_frame[0].tolist() == full.per_frame[i].tolist()
            np.testing.assert_array_equal(one.graphs[0][0], full.graphs[i][0])
            np.testing.assert_array_equal(one.graphs[0][1], full.graphs[i][1])
