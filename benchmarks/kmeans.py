"""The vocabulary's k-means (vpr/vlad.py `lloyd`): the centre sums by a product with the sparse
row-membership matrix (now) against sorting the rows and `np.add.reduceat` (before), on patches shaped
like the largest vocabulary fit (600 frames, VOCABULARY_FRAMES, × 130 patches of 384 values), in one run.

Run: .venv/bin/python benchmarks/kmeans.py [--frames 600] [--patches 130] [--iterations 20]
Both run the same number of Lloyd steps from the same seeding; the script prints seconds per step,
the ratio, and whether the two give the same centres once stored (16 significant bits). `reduceat`
does not add a centre's rows one after another, so the float64 centres differ in their last bits;
the stored vocabularies of every split measured were the same bytes (docs/performance.md).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from topobench_sim.vpr.vlad import _unit_rows, assign, lloyd, seed_centres
from topobench_sim.vpr.whitening import stored_transform


def lloyd_reduceat(x: np.ndarray, centres: np.ndarray, max_iterations: int) -> np.ndarray:
    """The previous implementation: rows sorted by centre, each centre's run summed by reduceat."""
    k = len(centres)
    labels = np.full(len(x), -1)
    for _ in range(max_iterations):
        new = assign(x, centres)
        if np.array_equal(new, labels):
            break
        labels = new
        counts = np.bincount(labels, minlength=k)
        order = np.argsort(labels, kind="stable")
        starts = np.searchsorted(labels[order], np.arange(k))
        sums = np.zeros_like(centres)
        used = counts > 0
        sums[used] = np.add.reduceat(x[order], starts[used], axis=0)
        if not used.all():
            served = np.sum(x * _unit_rows(centres)[labels], axis=1)
            for j, worst in zip(np.flatnonzero(~used), np.argsort(served, kind="stable")):
                sums[j], counts[j] = x[worst], 1
        centres = sums / counts[:, None]
    return centres


def patches(frames: int, per_frame: int, dim: int = 384, seed: int = 0) -> np.ndarray:
    """Unit rows around 64 directions, as value facets cluster."""
    rng = np.random.default_rng(seed)
    dirs = rng.normal(size=(64, dim))
    x = dirs[rng.integers(64, size=frames * per_frame)] + 0.8 * rng.normal(size=(frames * per_frame, dim))
    return _unit_rows(x)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=600)
    ap.add_argument("--patches", type=int, default=130)
    ap.add_argument("--iterations", type=int, default=20)
    args = ap.parse_args()
    x = patches(args.frames, args.patches)
    print(f"{len(x)} patches of {x.shape[1]} values, {args.iterations} Lloyd steps")
    for k in (16, 32):
        start = seed_centres(x, k, 0)
        times = {}
        for name, fn in (("reduceat (before)", lloyd_reduceat), ("sparse product (now)", lloyd)):
            t0 = time.perf_counter()
            out = fn(x, start, args.iterations)
            times[name] = (time.perf_counter() - t0) / args.iterations, out
        (a, ca), (b, cb) = times["reduceat (before)"], times["sparse product (now)"]
        same = np.array_equal(stored_transform(ca), stored_transform(cb))
        print(f"k {k}: {a * 1e3:.1f} ms per step before, {b * 1e3:.1f} ms now, {a / b:.2f}×; "
              f"stored centres {'the same' if same else 'DIFFERENT'} (float64 differs by ≤ {np.abs(ca - cb).max():.1e})")


if __name__ == "__main__":
    main()
