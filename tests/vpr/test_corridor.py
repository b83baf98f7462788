"""The real Milford 2013 corridor pair (tests/data/corridor): the copy is whole, and EfficientNet-Lite0
and its whitening behave on it as docs/vpr.md reports."""

from pathlib import Path

import numpy as np
import pytest

from topobench_sim.vpr import fit_whitening, get_model
from topobench_sim.vpr.images import load_rgb

CORRIDOR = Path(__file__).resolve().parents[1] / "data" / "corridor"


def _frames(part: str) -> list[Path]:
    return sorted((CORRIDOR / part).glob("*.jpg"))


def test_copy_is_complete_and_ground_truth_is_i_plus_minus_2():
    for name in ("README.md", "ReadMe.txt", "LICENSE", "ground_truth_new.npy"):
        assert (CORRIDOR / name).is_file(), name
    ref, query = _frames("ref"), _frames("query")
    assert [p.name for p in ref] == [p.name for p in query] == [f"{i:07d}.jpg" for i in range(111)]
    assert load_rgb(ref[0]).shape == (120, 160, 3)
    gt = np.load(CORRIDOR / "ground_truth_new.npy", allow_pickle=True)  # VPR-Bench's own file
    assert [int(r[0]) for r in gt] == list(range(111))
    assert all(list(r[1]) == list(range(max(0, i - 2), min(110, i + 2) + 1)) for i, r in enumerate(gt))


@pytest.fixture(scope="module")
def lite0_corridor():
    model = get_model("effnet-lite0-gem")
    return tuple(model.embed([load_rgb(p) for p in _frames(part)], batch=4) for part in ("ref", "query"))


def _recall(query: np.ndarray, ref: np.ndarray, tol: int) -> float:
    return float(np.mean(np.abs(np.argmax(query @ ref.T, axis=1) - np.arange(len(query))) <= tol))


def test_lite0_recognises_the_real_corridor_at_half_the_queries(lite0_corridor):
    # Measured 0.50 (±1) and 0.68 (±2) raw (benchmarks/vpr_quality.py); chance is about 3/111 and 5/111.
    ref, query = lite0_corridor
    assert _recall(query, ref, 1) >= 0.4 and _recall(query, ref, 2) >= 0.5
    same = np.sum(ref * query, axis=1)
    assert same.mean() > (query @ ref.T).mean()


def test_whitening_on_the_map_brings_unrelated_corridor_frames_near_zero(lite0_corridor):
    ref, query = lite0_corridor
    w = fit_whitening(ref, 64, get_model("effnet-lite0-gem").id)
    r, q = w.apply(ref), w.apply(query)
    i, j = np.meshgrid(np.arange(111), np.arange(111), indexing="ij")
    far = np.abs(i - j) >= 10
    raw_far, white_far = (query @ ref.T)[far].mean(), (q @ r.T)[far].mean()
    assert raw_far > 0.5 and abs(white_far) < 0.1, (raw_far, white_far)
    assert np.sum(r * q, axis=1).mean() > white_far + 0.1
