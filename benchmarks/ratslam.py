"""RatSLAM's speed per case, the pre-optimisation implementation against the current one, in one run.

Run: .venv/bin/python benchmarks/ratslam.py [SPLIT] [--cases N] [--grid 101] [--profile]
(default split: out/demo-new2/split, a generated demo split; `make demo` writes out/demo/split). Both
run the same cases in the split's order, each with its own map-phase memo starting empty (as one
`topobench evaluate` worker does); images are read once beforehand so that neither pays for a cold
disk. The old implementation is the oracle kept in tests/mappers/test_ratslam_equivalence.py; every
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


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("split", type=Path, nargs="?", default=ROOT / "out" / "demo-new2" / "split")
    ap.add_argument("--cases", type=int, default=0, help="every k-th case so that about N run (0: all)")
    ap.add_argument("--grid", type=int, default=101)
    ap.add_argument("--profile", action="store_true", help="profile the new implementation instead")
    args = ap.parse_args()
    if not (args.split / "split.json").is_file():
        sys.exit(f"benchmarks/ratslam.py: no split at {args.split} (pass one; `make demo` writes out/demo/split)")
    data = SplitData(args.split)
    cases = data.split.cases
    if args.cases:
        cases = cases[:: max(1, len(cases) // args.cases)][: args.cases]
    views = [data.view(c) for c in cases]
    for v in views:  # warm the disk cache for both
        for k in range(len(v.images)):
            v.image(k)
    taus = default_taus(fast.RatSLAM(), args.grid)
    maps = len({v.map_key() for v in views})
    frames = sum(len(v.images) for v in views)
    print(f"{args.split}: {len(views)} cases over {maps} maps, {frames} keyframes, {len(taus)} thresholds")
    fast._MAP_PHASE.clear()
    fast._TEMPLATES.clear()
    if args.profile:
        import cProfile
        import pstats
        pr = cProfile.Profile()
        pr.enable()
        timed(fast.RatSLAM(), views, taus)
        pr.disable()
        pstats.Stats(pr).sort_stats("tottime").print_stats(15)
        return
    t_new, c_new, new = timed(fast.RatSLAM(), views, taus)
    oracle._ORACLE_MAP_PHASE.clear()
    t_old, c_old, old = timed(oracle.OracleRatSLAM(), views, taus)
    for a, b in zip(new, old):
        oracle._assert_same(a, b)
    n = len(views)
    print(f"{'implementation':<16}{'wall s':>10}{'s / case':>10}{'CPU s / case':>14}")
    print(f"{'old (oracle)':<16}{t_old:>10.2f}{t_old / n:>10.3f}{c_old / n:>14.3f}")
    print(f"{'new':<16}{t_new:>10.2f}{t_new / n:>10.3f}{c_new / n:>14.3f}")
    print(f"ratio old / new: {t_old / t_new:.1f}× wall, {c_old / c_new:.1f}× CPU; answers identical on all {n} cases "
          f"(pred, per_frame, graphs; {int(np.sum([(o.pred >= 0).sum() for o in new]))} answered case-thresholds)")


if __name__ == "__main__":
    main()
