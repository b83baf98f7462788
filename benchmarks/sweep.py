"""Speed of each mapper's one-pass τ sweep against re-running it once per threshold (prints ratios).

Run: .venv/bin/python benchmarks/sweep.py [SPLIT] [--cases 6] [--grid 101]
(default split: the shipped example; FAB-MAP is fitted as evaluation fits it: on the split's
training traversals, or its default codebook).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from topobench_sim.errors import InputError
from topobench_sim.io.split_view import SplitData
from topobench_sim.mappers import available, default_taus, get_mapper
from topobench_sim.running import MapperSpec, fitted_mapper

EXAMPLE = Path(__file__).resolve().parents[1] / "tests" / "data" / "example-split"


def measure(split: Path, cases: int = 6, grid: int = 101) -> list[tuple[str, float, float] | tuple[str, str]]:
    """Per mapper: (name, one-pass s, per-τ s) on `cases` cases of `split`, or (name, why skipped)."""
    data = SplitData(split)
    chosen = data.split.cases[:: max(1, len(data.split.cases) // cases)][:cases]
    views = [data.view(c) for c in chosen]
    rows: list = []
    for name in available():
        try:  # fitted as evaluation fits it (FAB-MAP: its codebook from the training images, or the default)
            mapper = fitted_mapper(MapperSpec(name, {}), data)
            taus = default_taus(mapper, grid)
            for v in views:  # warm-up: FAB-MAP caches each image's words here
                mapper.run(v, taus[:1])
        except InputError as exc:
            rows.append((name, exc.what))
            continue
        fresh = name == "ratslam"  # RatSLAM keeps its map between runs of one instance
        t0 = time.perf_counter()
        one = [(get_mapper(name) if fresh else mapper).run(v, taus).pred for v in views]
        t_one = time.perf_counter() - t0
        t0 = time.perf_counter()
        each = [[(get_mapper(name) if fresh else mapper).run(v, np.array([t])).pred[0] for t in taus] for v in views]
        t_each = time.perf_counter() - t0
        assert all(a.tolist() == b for a, b in zip(one, each)), name
        rows.append((name, t_one, t_each))
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("split", type=Path, nargs="?", default=EXAMPLE)
    ap.add_argument("--cases", type=int, default=6)
    ap.add_argument("--grid", type=int, default=101)
    args = ap.parse_args()
    print(f"{args.split.name}: {args.cases} cases, {args.grid} thresholds")
    print(f"{'mapper':<10}{'one pass s':>12}{'per-τ s':>12}{'ratio':>9}{'cases/s':>10}")
    for row in measure(args.split, args.cases, args.grid):
        if len(row) == 2:
            print(f"{row[0]:<10}  skipped: {row[1]}")
        else:
            name, t_one, t_each = row
            print(f"{name:<10}{t_one:>12.3f}{t_each:>12.3f}{t_each / t_one:>8.1f}×{args.cases / t_one:>10.1f}")


if __name__ == "__main__":
    main()
