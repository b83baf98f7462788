"""RatSLAM's speed per case, the pre-optimisation implementation against the current one, in one run.

Run: .venv/bin/python benchmarks/ratslam.py [SPLIT] [--cases N] [--oracle-cases 12] [--profile]
(default split: out/demo/split, what `make demo` writes). The current implementation runs every case
(or every k-th, --cases) in the split's order with its map-phase memo starting empty, as one
`topobench evaluate` worker does; the previous one re-runs the first --oracle-cases of them (it takes
about 10 s a case). Images are read once beforehand so that neither pays for a cold disk. The old implementation is the oracle kept in tests/mappers/test_ratslam_equivalence.py; every
answer (pred, per_frame, graphs) is checked equal.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from tests.mappers import test_ratslam_equivalence as oracle
from topobench_sim.io.split_view import SplitData
from topobench_sim.mappers import default_taus
from topobench_sim.mappers import ratslam as fast


def timed(mapper, views, taus) -> tuple[float, float, list]:
    """Wall and CPU seconds of running `mapper` over `views`, and its outputs."""
    t0, c0 = time.perf_counter(), time.process_time()
    out = [mapper.run(v, taus) for v in views]
    return time.perf_counter() - t0, time.process_time() - c0, out


def report(split: Path, cases: int = 0, grid: int = 101, oracle_cases: int = 12) -> list[str]:
    """Lines: the current implementation's seconds per case over the split's cases (every k-th when
    `cases`), and the previous implementation on the first `oracle_cases` of them, answers checked equal."""
    data = SplitData(split)
    chosen = data.split.cases
    if cases:
        chosen = chosen[:: max(1, len(chosen) // cases)][:cases]
    views = [data.view(c) for c in chosen]
    for v in views:  # warm the disk cache for both
        for k in range(len(v.images)):
            v.image(k)
    taus = default_taus(fast.RatSLAM(), grid)
    maps = len({v.map_key() for v in views})
    frames = sum(len(v.images) for v in views)
    lines = [f"{split}: {len(views)} cases over {maps} maps, {frames} keyframes, {len(taus)} thresholds"]
    fast._MAP_PHASE.clear()
    fast._TEMPLATES.clear()
    t_new, c_new, new = timed(fast.RatSLAM(), views, taus)
    n, k = len(views), min(oracle_cases, len(views))
    lines.append(f"{'implementation':<16}{'cases':>7}{'wall s':>10}{'s / case':>10}{'CPU s / case':>14}")
    lines.append(f"{'new':<16}{n:>7}{t_new:>10.2f}{t_new / n:>10.3f}{c_new / n:>14.3f}")
    if k:
        fast._MAP_PHASE.clear()
        fast._TEMPLATES.clear()
        t_sub, c_sub, sub = timed(fast.RatSLAM(), views[:k], taus)  # the same cases, from a cold memo
        oracle._ORACLE_MAP_PHASE.clear()
        t_old, c_old, old = timed(oracle.OracleRatSLAM(), views[:k], taus)
        for a, b in zip(sub, old):
            oracle._assert_same(a, b)
        lines.append(f"{'old (oracle)':<16}{k:>7}{t_old:>10.2f}{t_old / k:>10.3f}{c_old / k:>14.3f}")
        lines.append(f"{'new, same':<16}{k:>7}{t_sub:>10.2f}{t_sub / k:>10.3f}{c_sub / k:>14.3f}")
        answered = int(np.sum([(o.pred >= 0).sum() for o in sub]))
        lines.append(f"ratio old / new on those {k}: {t_old / t_sub:.1f}× wall; answers identical (pred, per_frame, "
                     f"graphs; {answered} answered case-thresholds)")
    return lines


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("split", type=Path, nargs="?", default=ROOT / "out" / "demo" / "split")
    ap.add_argument("--cases", type=int, default=0, help="every k-th case so that about N run (0: all)")
    ap.add_argument("--oracle-cases", type=int, default=12, help="cases the previous implementation re-runs (0: none)")
    ap.add_argument("--grid", type=int, default=101)
    ap.add_argument("--profile", action="store_true", help="profile the new implementation instead")
    args = ap.parse_args()
    if not (args.split / "split.json").is_file():
        sys.exit(f"benchmarks/ratslam.py: no split at {args.split} (pass one; `make demo` writes out/demo/split)")
    if args.profile:
        import cProfile
        import pstats

        data = SplitData(args.split)
        views = [data.view(c) for c in data.split.cases[: args.cases or None]]
        pr = cProfile.Profile()
        pr.enable()
        timed(fast.RatSLAM(), views, default_taus(fast.RatSLAM(), args.grid))
        pr.disable()
        pstats.Stats(pr).sort_stats("tottime").print_stats(15)
        return
    print("\n".join(report(args.split, args.cases, args.grid, args.oracle_cases)))


if __name__ == "__main__":
    main()
