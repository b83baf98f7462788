"""VLAD over a vocabulary (AnyLoc): k-means and the aggregation against brute-force loops, a refit on
the same frames gives the same bytes, and a bad vocabulary file is one line naming it."""

import math

import numpy as np
import pytest

from tests.conftest import topobench
from topobench_sim.errors import InputError
from topobench_sim.vpr.vlad import (Vocabulary, assign, fit_vocabulary, lloyd, load_vocabulary, seed_centres, vlad)


def _unit(v):
    n = math.sqrt(sum(a * a for a in v))
    return [a / n for a in v] if n > 0 else list(v)


def brute_vlad(patches: np.ndarray, centres: np.ndarray) -> np.ndarray:
    """VLAD by the definition, one patch and one centre at a time in plain Python."""
    out = []
    cn = [_unit(c) for c in centres.tolist()]
    for image in patches.tolist():
        sums = [[0.0] * centres.shape[1] for _ in centres]
        used = [False] * len(centres)
        for p in image:
            x = _unit(p)
            cos = [sum(a * b for a, b in zip(x, c)) for c in cn]
            j = cos.index(max(cos))
            used[j] = True
            sums[j] = [s + a - b for s, a, b in zip(sums[j], x, centres[j].tolist())]
        flat = []
        for j, s in enumerate(sums):
            flat += _unit(s) if used[j] else [0.0] * len(s)
        out.append(_unit(flat))
    return np.array(out)


def brute_lloyd(x: np.ndarray, centres: np.ndarray) -> tuple[np.ndarray, list[int]]:
    """Lloyd's algorithm by the definition: loops over rows and centres until no label changes."""
    rows, c = x.tolist(), centres.tolist()
    labels = [-1] * len(rows)
    while True:
        new = []
        for r in rows:
            cos = [sum(a * b for a, b in zip(r, _unit(cj))) for cj in c]
            new.append(cos.index(max(cos)))
        if new == labels:
            return np.array(c), labels
        labels = new
        for j in range(len(c)):
            members = [r for r, lab in zip(rows, labels) if lab == j]
            if members:
                c[j] = [sum(col) / len(members) for col in zip(*members)]


def _clustered(seed: int, n: int = 60, d: int = 5, k: int = 3) -> np.ndarray:
    rng = np.random.default_rng(seed)
    dirs = rng.normal(size=(k, d))
    x = dirs[rng.integers(k, size=n)] + 0.3 * rng.normal(size=(n, d))
    return x / np.linalg.norm(x, axis=1, keepdims=True)


def test_vlad_equals_the_definition_computed_by_hand():
    rng = np.random.default_rng(3)
    centres = rng.normal(size=(4, 6)) * 0.5
    patches = rng.normal(size=(3, 9, 6)).astype(np.float32)
    patches[2] = patches[2, :1]  # one image whose patches all fall to one centre: the others stay zero
    got = vlad(patches, centres)
    np.testing.assert_allclose(got, brute_vlad(patches, centres), atol=2e-7)
    assert got.shape == (3, 24) and got.dtype == np.float32
    assert np.count_nonzero(np.abs(got[2].reshape(4, 6)).sum(axis=1)) == 1


def test_two_obvious_clusters_give_their_means():
    # Hand-worked: unit vectors around +x and around +y; the centres are their means.
    a = np.array([[1.0, 0.1], [1.0, -0.1], [1.0, 0.0]])
    b = np.array([[0.1, 1.0], [-0.1, 1.0]])
    x = np.concatenate([a, b])
    x = x / np.linalg.norm(x, axis=1, keepdims=True)
    v = fit_vocabulary(x, 2, seed=0)
    order = np.argsort(-v.centres[:, 0])
    np.testing.assert_allclose(v.centres[order], [x[:3].mean(0), x[3:].mean(0)], atol=1e-4)  # 16-bit storage


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_lloyd_equals_the_loop_from_the_same_start(seed):
    x = _clustered(seed)
    start = seed_centres(x, 3, seed)
    fast = lloyd(x, start)
    slow, labels = brute_lloyd(x, start)
    np.testing.assert_array_equal(fast, slow)  # bit for bit: each centre's rows are summed in row order
    assert assign(x, fast).tolist() == labels


def test_seeding_draws_distinct_rows_of_the_data():
    x = _clustered(4, n=40)
    c = seed_centres(x, 5, 0)
    hits = [int(np.flatnonzero(np.all(np.isclose(x, row), axis=1))[0]) for row in c]
    assert len(set(hits)) == 5
    np.testing.assert_array_equal(c, seed_centres(x, 5, 0))  # seeded


def test_an_empty_centre_is_moved_onto_a_row():
    x = _clustered(5, n=30)
    start = np.concatenate([seed_centres(x, 2, 0), -x[:1] * 0 + 10.0])  # a far centre no row picks at first
    out = lloyd(x, start)
    assert len(np.unique(assign(x, out))) == 3


def test_refit_on_the_same_patches_gives_the_same_bytes(tmp_path):
    x = np.random.default_rng(7).normal(size=(500, 16)).astype(np.float32)
    fit_vocabulary(x, 8, "m", seed=0, frames=5).save(tmp_path / "a.npz")
    fit_vocabulary(x.copy(), 8, "m", seed=0, frames=5).save(tmp_path / "b.npz")
    assert (tmp_path / "a.npz").read_bytes() == (tmp_path / "b.npz").read_bytes()
    v = load_vocabulary(tmp_path / "a.npz", "m")
    assert (v.k, v.base_id, v.frames, v.seed) == (8, "m", 5, 0) and v.tag == "vlad8"
    assert fit_vocabulary(x, 8, "m", seed=1).digest != v.digest


def test_bad_vocabulary_files_are_one_line_naming_them(tmp_path):
    junk = tmp_path / "junk.npz"
    junk.write_bytes(b"PK\x03\x04 not really a zip")
    with pytest.raises(InputError, match="not a readable vocabulary file") as info:
        load_vocabulary(junk)
    assert str(junk) in str(info.value)
    other = tmp_path / "whitening.npz"
    from topobench_sim.vpr import fit_whitening

    fit_whitening(np.random.default_rng(0).normal(size=(20, 4)), 2, "m").save(other)
    with pytest.raises(InputError, match="not a VLAD vocabulary"):
        load_vocabulary(other)
    Vocabulary(np.zeros((2, 3), np.float32), "model-a").save(tmp_path / "v.npz")
    with pytest.raises(InputError, match="fitted for model-a, not model-b"):
        load_vocabulary(tmp_path / "v.npz", "model-b")


def test_the_cli_refuses_a_damaged_or_foreign_vocabulary_in_one_line(tmp_path):
    from topobench_sim.vpr import get_model

    base = get_model("dinov2s-b6-vlad")
    trav = tmp_path / "t"
    _write_traversal(trav, 2)
    (tmp_path / "damaged.npz").write_bytes(b"\x00" * 40)
    Vocabulary(np.zeros((4, base.dim), np.float32), "another-model").save(tmp_path / "foreign.npz")
    for name, why in (("damaged.npz", "not a readable vocabulary file"), ("foreign.npz", "fitted for another-model")):
        r = topobench("embed", trav, "--model", "dinov2s-b6-vlad", "--vocabulary", tmp_path / name, "--quiet")
        lines = r.stderr.strip().splitlines()
        assert r.returncode == 2 and len(lines) == 1, r.stderr
        assert lines[0].startswith(f"topobench: error: {tmp_path / name}") and why in lines[0]
        assert not (tmp_path / "descriptors").exists()  # nothing half-written
    r = topobench("embed", trav, "--model", "dinov2s-b6-vlad", "--quiet")
    assert r.returncode == 2 and "needs a vocabulary" in r.stderr


def _write_traversal(folder, n: int) -> None:
    """A real traversal folder of n frames of the Milford corridor (tests/data/corridor)."""
    import shutil
    from pathlib import Path

    from topobench_sim.io.traversal import write_traversal
    from topobench_sim.records import Frame, Intrinsics, Traversal, TraversalMeta

    src = Path(__file__).resolve().parents[1] / "data" / "corridor" / "ref"
    (folder / "images").mkdir(parents=True)
    frames = []
    for i in range(n):
        shutil.copy(src / f"{i:07d}.jpg", folder / "images" / f"{i:06d}.jpg")
        frames.append(Frame(i, 0.2 * i, f"images/{i:06d}.jpg", float(i), 0.0, 0.0, 0.0, float(i)))
    meta = TraversalMeta("corridor", "day", Intrinsics(160, 120, 100.0, 100.0, 80.0, 60.0), "Milford 2013", "MIT")
    write_traversal(Traversal(folder.name, meta, tuple(frames)), folder)
