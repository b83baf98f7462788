"""Every figure of docs/performance.md in one run on this machine: render frames/s, embedding
images/s, one-pass vs per-τ sweep ratio per mapper, similarity-matrix throughput as a share of
numpy's raw matrix product, and the peak memory of `generate` and `evaluate` at two split sizes.

Run: .venv/bin/python benchmarks/run_all.py [--work DIR] [--frames 24]
(about 10 minutes on 2 cores; it generates two small splits of a tiny scene in --work).
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import render as render_bench
import sweep as sweep_bench
import vpr as vpr_bench

ROOT = Path(__file__).resolve().parents[1]
TOPOBENCH = str(Path(sys.executable).parent / "topobench")
TINY_SCENE = """name: tiny-corridor
layout: corridor
size: [24, 8]
seed: 4
rooms: 6
furniture_density: 0.8
camera: {width: 96, height: 72, fov_deg: 75, height_m: 1.3}
twins: [{source: room-0, target: room-4, fidelity: 1.0}, {source: room-1, target: room-3, fidelity: 0.5}]
"""
# Two sizes of one recipe: 4× the worlds and 4× the cases.
SIZES = {"small": (1, {"A+P": 2, "P.O.": 4, "A.O.": 2}), "large": (4, {"A+P": 8, "P.O.": 16, "A.O.": 8})}


def peak_rss_mib(cmd: list[str]) -> tuple[float, float]:
    """(peak resident memory in MiB, wall seconds) of a command run in a fresh child process.
    ru_maxrss of RUSAGE_CHILDREN is the largest child's peak; a wrapper keeps runs apart."""
    probe = ("import resource, subprocess, sys; r = subprocess.run(sys.argv[1:], stdout=subprocess.DEVNULL, "
             "stderr=subprocess.PIPE, text=True); sys.exit(r.stderr[-2000:]) if r.returncode else "
             "print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)")
    t0 = time.perf_counter()
    out = subprocess.run([sys.executable, "-c", probe, *cmd], capture_output=True, text=True)
    if out.returncode:
        raise SystemExit(f"{' '.join(cmd)} failed: {out.stderr}")
    return int(out.stdout.strip()) / 1024, time.perf_counter() - t0


def section(title: str) -> None:
    print(f"\n## {title}\n", flush=True)


def bench_render(frames: int) -> None:
    section("Rendering (pyrender, EGL, 320×240)")
    print(f"{'scene':<18}{'frames/s':>10}")
    for path in sorted((ROOT / "scenes").glob("*.yaml")):
        name, _, _, rates = render_bench.measure(path, frames, sizes=((320, 240),))
        print(f"{name:<18}{rates[0]:>10.1f}", flush=True)


def bench_embed() -> None:
    from topobench_sim.vpr import get_model

    section("Embedding (default model effnet-lite0-gem, 240×320, onnxruntime CPU)")
    rates = vpr_bench.measure(get_model("effnet-lite0-gem"), images=32)
    print(f"{'batch':<8}{'images/s':>10}")
    for b, r in zip((1, 4, 16), rates):
        print(f"{b:<8}{r:>10.1f}")


def make_splits(work: Path) -> dict[str, Path]:
    section("Peak memory of generate (--jobs 1: one process holds everything)")
    (work / "tiny-corridor.yaml").write_text(TINY_SCENE)
    splits = {}
    print(f"{'size':<8}{'worlds':>7}{'cases':>7}{'peak MiB':>10}{'wall s':>9}")
    for size, (worlds, cases) in SIZES.items():
        recipe = work / f"tiny-{size}.yaml"
        recipe.write_text(f"name: tiny-{size}\nseed: 3\nscenes: [tiny-corridor.yaml]\nworlds: {worlds}\n"
                          f"cases: {{A+P: {cases['A+P']}, P.O.: {cases['P.O.']}, A.O.: {cases['A.O.']}}}\n"
                          "max_rounds: 4\nwhitening_dim: 16\ntest_conditions: [{lighting: dusk}]\n")
        out = work / f"split-{size}"
        mib, wall = peak_rss_mib([TOPOBENCH, "generate", str(recipe), "--out", str(out), "--force", "--quiet"])
        n = sum(1 for line in (out / "cases.jsonl").read_text().splitlines() if line.strip())
        print(f"{size:<8}{worlds:>7}{n:>7}{mib:>10.0f}{wall:>9.1f}", flush=True)
        splits[size] = out
    return splits


def bench_evaluate_memory(splits: dict[str, Path], work: Path) -> None:
    section("Peak memory of evaluate (six baselines, --jobs 1)")
    print(f"{'size':<8}{'cases':>7}{'peak MiB':>10}{'wall s':>9}")
    for size, split in splits.items():
        n = sum(1 for line in (split / "cases.jsonl").read_text().splitlines() if line.strip())
        mib, wall = peak_rss_mib([TOPOBENCH, "evaluate", str(split), "--suite", str(ROOT / "eval" / "topobench.yaml"),
                                  "--out", str(work / f"run-{size}"), "--force", "--quiet"])
        print(f"{size:<8}{n:>7}{mib:>10.0f}{wall:>9.1f}", flush=True)


def bench_sweep(split: Path) -> None:
    section(f"One-pass τ sweep vs a re-run per τ (101 thresholds, 6 cases of {split.name})")
    print(f"{'mapper':<10}{'one pass s':>12}{'per-τ s':>12}{'ratio':>9}")
    for row in sweep_bench.measure(split, cases=6, grid=101):
        if len(row) == 2:
            print(f"{row[0]:<10}  skipped: {row[1]}")
        else:
            print(f"{row[0]:<10}{row[1]:>12.3f}{row[2]:>12.3f}{row[2] / row[1]:>8.1f}×", flush=True)


def _best(fn, repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def bench_similarity(split: Path) -> None:
    """Our similarity paths against np.matmul on the same, already gathered, operands."""
    from topobench_sim.ambiguity.rederive import case_similarity
    from topobench_sim.io.split_view import SplitData
    from topobench_sim.io.descriptors import read_descriptors

    data = SplitData(split)
    cases = data.split.cases[:200]  # enough for a stable figure
    names = sorted({r.traversal for c in cases for r in (c.map, c.intermediate, c.test)})
    desc = {n: read_descriptors(split, data.split.params.model, n)[0] for n in names}
    gathered = []
    for c in cases:
        prior = np.concatenate([desc[c.map.traversal][list(c.map.frames)],
                                desc[c.intermediate.traversal][list(c.intermediate.frames)]])
        gathered.append((desc[c.test.traversal][list(c.test.frames)], np.ascontiguousarray(prior.T)))
    flops = sum(2 * a.shape[0] * a.shape[1] * b.shape[1] for a, b in gathered)
    t_raw = _best(lambda: [a @ b for a, b in gathered], 20)
    t_case = _best(lambda: [case_similarity(c, desc) for c in cases], 20)
    t_view = _best(lambda: [data.view(c).sim for c in cases], 3)
    pairs = [(desc[a], desc[b]) for a in names for b in names if a != b][:20]
    pflops = sum(2 * a.shape[0] * a.shape[1] * b.shape[0] for a, b in pairs)
    pre = [(a, np.ascontiguousarray(b.T)) for a, b in pairs]
    t_praw = _best(lambda: [a @ b for a, b in pre], 20)
    t_pair = _best(lambda: [a @ b.T for a, b in pairs], 20)
    section(f"Similarity matrices ({len(cases)} cases of {split.name}, {gathered[0][0].shape[1]}-d float32)")
    print(f"{'path':<44}{'GFLOP/s':>9}{'share of numpy':>16}")
    print(f"{'numpy matmul, case shapes, pre-gathered':<44}{flops / t_raw / 1e9:>9.2f}{1:>15.0%}")
    print(f"{'case_similarity (gather + product)':<44}{flops / t_case / 1e9:>9.2f}{t_raw / t_case:>15.0%}")
    print(f"{'SplitData.view (poses, odometry, similarity)':<44}{flops / t_view / 1e9:>9.2f}{t_raw / t_view:>15.0%}")
    print(f"{'numpy matmul, traversal × traversal':<44}{pflops / t_praw / 1e9:>9.2f}{1:>15.0%}")
    print(f"{'mining: test @ map.T (generate)':<44}{pflops / t_pair / 1e9:>9.2f}{t_praw / t_pair:>15.0%}")


def bench_scoring() -> None:
    from topobench_sim.records import CASE_TYPES
    from topobench_sim.scoring import type_counts
    from topobench_sim.scoring.rates import bla

    rng = np.random.default_rng(0)
    cases, taus = 600, 101
    types = rng.integers(0, len(CASE_TYPES), cases)
    success = rng.random((cases, taus)) > 0.5
    mask = rng.random(cases) > 0.2
    t = _best(lambda: bla(*type_counts(types, success, mask)), 20)
    section("Scoring")
    print(f"counts + BLA over {cases} cases × {taus} thresholds: {t * 1e3:.2f} ms "
          f"({cases * taus / t / 1e6:.0f} M outcomes/s)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--work", type=Path, default=None, help="folder for the generated splits (default: a temporary one)")
    ap.add_argument("--frames", type=int, default=24, help="frames rendered per scene")
    ap.add_argument("--split", type=Path, default=None,
                    help="a generated split for the sweep and similarity figures (default: the larger tiny split)")
    args = ap.parse_args()
    work = args.work or Path(tempfile.mkdtemp(prefix="topobench-bench-"))
    work.mkdir(parents=True, exist_ok=True)
    print(f"# topobench-sim benchmarks on {os.cpu_count()} CPUs ({time.strftime('%Y-%m-%d')})")
    started = time.perf_counter()
    bench_render(args.frames)
    bench_embed()
    splits = make_splits(work)
    bench_evaluate_memory(splits, work)
    bench_sweep(args.split or splits["large"])
    bench_similarity(args.split or splits["large"])
    bench_scoring()
    print(f"\n(all in {time.perf_counter() - started:.0f} s; splits in {work})")
    if args.work is None:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
