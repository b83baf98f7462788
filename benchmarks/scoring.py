"""Throughput of the one-pass τ sweep against a per-threshold Python loop (prints ratios, not asserts).

Run: .venv/bin/python benchmarks/scoring.py [--cases 600] [--taus 101] [--mappers 6]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from topobench_sim.records import CASE_TYPES
from topobench_sim.scoring import Outcomes, summarise, type_counts
from topobench_sim.scoring.rates import bla


def per_tau_loop(types: np.ndarray, roles: np.ndarray, success: np.ndarray) -> list[float]:
    """The naive way: one pass over the cases for every threshold."""
    out = []
    for ti in range(success.shape[1]):
        k, n = [0, 0, 0], [0, 0, 0]
        for c in range(len(types)):
            if roles[c] == 1:
                n[types[c]] += 1
                k[types[c]] += int(success[c, ti])
        out.append(float(bla(np.array(k), np.array(n))))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=600)
    ap.add_argument("--taus", type=int, default=101)
    ap.add_argument("--mappers", type=int, default=6)
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    types = rng.integers(0, len(CASE_TYPES), args.cases)
    roles = (rng.random(args.cases) > 0.2).astype(int)
    taus = np.linspace(0, 1, args.taus)
    success = rng.random((args.cases, args.taus)) > 0.5

    t0 = time.perf_counter()
    for _ in range(args.mappers):
        k, n = type_counts(types, success, roles == 1)
        fast = bla(k, n)
    t_fast = time.perf_counter() - t0
    t0 = time.perf_counter()
    for _ in range(args.mappers):
        slow = per_tau_loop(types, roles, success)
    t_slow = time.perf_counter() - t0
    assert np.allclose(fast, slow)
    t0 = time.perf_counter()
    for _ in range(args.mappers):
        summarise(Outcomes(tuple(map(str, range(args.cases))), types, roles, taus, success))
    t_full = time.perf_counter() - t0
    cells = args.cases * args.taus * args.mappers
    print(f"{args.cases} cases × {args.taus} thresholds × {args.mappers} mappers")
    print(f"  counts + BLA, vectorised : {t_fast * 1e3:8.2f} ms  ({cells / t_fast / 1e6:8.1f} M outcomes/s)")
    print(f"  counts + BLA, per-τ loop : {t_slow * 1e3:8.2f} ms  ({cells / t_slow / 1e6:8.3f} M outcomes/s)")
    print(f"  speed-up                 : {t_slow / t_fast:8.1f}×")
    print(f"  full summary (intervals, operating points): {t_full * 1e3:.1f} ms for {args.mappers} mappers")


if __name__ == "__main__":
    main()
