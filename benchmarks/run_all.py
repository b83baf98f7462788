"""Every figure of docs/performance.md in one run on this machine: render frames/s against the
one-mesh probe, embedding images/s against a bare onnxruntime session, the scaling of `generate`
and `evaluate` (time and peak memory at 1×, 2×, 4× the cases of one recipe; --jobs 1 vs 2),
RatSLAM seconds per case, one-pass vs per-τ sweep ratio per mapper, similarity-matrix throughput
as a share of numpy's raw matrix product, and scoring throughput.

Run: .venv/bin/python benchmarks/run_all.py [--work DIR] [--split SPLIT]
(about 15 minutes on 2 cores; it generates four small splits of the tiny scene in --work). The
full benchmark's own figures (generate and evaluate of topobench-sim) are one command each,
timed as docs/performance.md shows.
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

import ratslam as ratslam_bench
import render as render_bench
import sweep as sweep_bench
import vpr as vpr_bench

ROOT = Path(__file__).resolve().parents[1]
TOPOBENCH = str(Path(sys.executable).parent / "topobench")
# One recipe at 1×, 2× and 4× its cases (and worlds): the shipped tiny scene.
SCALES = (1, 2, 4)
BASE_CASES = {"A+P": 2, "P.O.": 4, "A.O.": 2}
RENDER_FPS_MIN, RENDER_PROBE_SHARE_MIN, EMBED_SHARE_MIN = 30.0, 0.6, 0.9  # issue #16's acceptance


def peak_rss_mib(cmd: list[str]) -> tuple[float, float]:
    """(peak resident memory in MiB of the largest process, wall seconds) of a command run in a fresh
    child process. ru_maxrss of RUSAGE_CHILDREN is the largest descendant's peak; a wrapper keeps runs apart."""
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


def _mark(ok: bool) -> str:
    return "ok" if ok else "BELOW"


def bench_render(frames: int, rounds: int) -> None:
    section(f"Rendering at 320×240 (pyrender, EGL; best of {rounds} rounds of {frames} frames)")
    print(f"{'scene':<18}{'draw calls':>11}{'frames/s':>10}{'probe':>8}{'share':>7}  (≥ {RENDER_FPS_MIN:.0f} fps, "
          f"≥ {RENDER_PROBE_SHARE_MIN} of probe)")
    for path in sorted((ROOT / "scenes").glob("*.yaml")):
        r = render_bench.measure(path, frames, rounds, sizes=((320, 240),))
        f = r.fps[(320, 240)]
        share = f["new"] / f["probe"]
        print(f"{r.name:<18}{r.calls['new']:>11}{f['new']:>10.1f}{f['probe']:>8.1f}{share:>7.2f}  "
              f"{_mark(f['new'] >= RENDER_FPS_MIN)} / {_mark(share >= RENDER_PROBE_SHARE_MIN)}", flush=True)


def bench_embed() -> None:
    from topobench_sim.vpr import DEFAULT_MAPPING_MODEL, DEFAULT_MODEL, get_model

    section("Embedding (240×320 images, onnxruntime CPU): ours against a bare session, batch 4 (the default), "
            "taking turns, best of 5 rounds each")
    print(f"{'model':<20}{'ours img/s':>11}{'bare img/s':>11}{'share':>7}  (≥ {EMBED_SHARE_MIN})")
    for name in (DEFAULT_MODEL, DEFAULT_MAPPING_MODEL):  # typing and mapping
        model = get_model(name)
        ours, bare = vpr_bench.measure_share(model, images=32, batch=4, rounds=5)
        print(f"{name:<20}{ours:>11.1f}{bare:>11.1f}{ours / bare:>7.2f}  {_mark(ours / bare >= EMBED_SHARE_MIN)}",
              flush=True)


def _count(split: Path) -> int:
    return sum(1 for line in (split / "cases.jsonl").read_text().splitlines() if line.strip())


def bench_scaling(work: Path) -> dict[int, Path]:
    """Time and peak memory of generate and evaluate at 1×, 2×, 4× the cases of one recipe, and
    --jobs 1 against --jobs 2 at 4×."""
    section("Scaling: the tiny recipe at 1×, 2×, 4× its cases and worlds")
    print(f"{'scale':<7}{'worlds':>7}{'cases':>7}{'jobs':>6}{'generate s':>12}{'peak MiB':>10}"
          f"{'evaluate s':>12}{'peak MiB':>10}{'s / case':>10}")
    splits = {}
    for scale in SCALES:
        for jobs in ((1, 2) if scale == SCALES[-1] else (1,)):
            cases = {t: n * scale for t, n in BASE_CASES.items()}
            recipe = work / f"tiny-{scale}x.yaml"
            recipe.write_text(f"name: tiny-{scale}x\nseed: 3\nscenes: [tiny-corridor]\nworlds: {scale}\n"
                              f"cases: {{A+P: {cases['A+P']}, P.O.: {cases['P.O.']}, A.O.: {cases['A.O.']}}}\n"
                              "max_rounds: 4\nwhitening_dim: 16\ntest_conditions: [{lighting: dusk}]\n")
            out, run = work / f"split-{scale}x-j{jobs}", work / f"run-{scale}x-j{jobs}"
            g_mib, g_s = peak_rss_mib([TOPOBENCH, "generate", str(recipe), "--out", str(out), "--jobs", str(jobs),
                                       "--force", "--quiet"])
            e_mib, e_s = peak_rss_mib([TOPOBENCH, "evaluate", str(out), "--suite", "topobench", "--out", str(run),
                                       "--jobs", str(jobs), "--force", "--quiet"])
            n = _count(out)
            print(f"{f'{scale}×':<7}{scale:>7}{n:>7}{jobs:>6}{g_s:>12.1f}{g_mib:>10.0f}{e_s:>12.1f}{e_mib:>10.0f}"
                  f"{(g_s + e_s) / n:>10.2f}", flush=True)
            splits.setdefault(scale, out)
    return splits


def bench_ratslam(split: Path, oracle_cases: int) -> None:
    section(f"RatSLAM per case on {split.name} (answers checked against the previous implementation)")
    for line in ratslam_bench.report(split, oracle_cases=oracle_cases):
        print(line, flush=True)


def bench_sweep(split: Path) -> None:
    section(f"One-pass τ sweep vs a re-run per τ (101 thresholds, 6 cases of {split.name})")
    print(f"{'mapper':<10}{'one pass s':>12}{'per-τ s':>12}{'ratio':>9}")
    for row in sweep_bench.measure(split, cases=6, grid=101):
        if len(row) == 2:
            print(f"{row[0]:<10}  skipped: {row[1]}")
        else:
            print(f"{row[0]:<10}{row[1]:>12.3f}{row[2]:>12.3f}{row[2] / row[1]:>8.1f}×", flush=True)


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
    t_raw = vpr_bench.best_seconds(lambda: [a @ b for a, b in gathered], 20)
    t_case = vpr_bench.best_seconds(lambda: [case_similarity(c, desc) for c in cases], 20)
    t_view = vpr_bench.best_seconds(lambda: [data.view(c).sim for c in cases], 3)
    pairs = [(desc[a], desc[b]) for a in names for b in names if a != b][:20]
    pflops = sum(2 * a.shape[0] * a.shape[1] * b.shape[0] for a, b in pairs)
    pre = [(a, np.ascontiguousarray(b.T)) for a, b in pairs]
    t_praw = vpr_bench.best_seconds(lambda: [a @ b for a, b in pre], 20)
    t_pair = vpr_bench.best_seconds(lambda: [a @ b.T for a, b in pairs], 20)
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
    t = vpr_bench.best_seconds(lambda: bla(*type_counts(types, success, mask)), 20)
    section("Scoring")
    print(f"counts + BLA over {cases} cases × {taus} thresholds: {t * 1e3:.2f} ms "
          f"({cases * taus / t / 1e6:.0f} M outcomes/s)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--work", type=Path, default=None, help="folder for the generated splits (default: a temporary one)")
    ap.add_argument("--frames", type=int, default=24, help="frames rendered per scene and round")
    ap.add_argument("--rounds", type=int, default=3, help="rendering rounds (the best counts)")
    ap.add_argument("--split", type=Path, default=None,
                    help="a generated split for the RatSLAM, sweep and similarity figures (default: the 4× tiny split)")
    ap.add_argument("--oracle-cases", type=int, default=12, help="cases RatSLAM's previous implementation re-runs")
    args = ap.parse_args()
    work = args.work or Path(tempfile.mkdtemp(prefix="topobench-bench-"))
    work.mkdir(parents=True, exist_ok=True)
    print(f"# topobench-sim benchmarks on {os.cpu_count()} CPUs ({time.strftime('%Y-%m-%d')})")
    started = time.perf_counter()
    bench_render(args.frames, args.rounds)
    bench_embed()
    splits = bench_scaling(work)
    split = args.split or splits[SCALES[-1]]
    bench_ratslam(split, args.oracle_cases)
    bench_sweep(split)
    bench_similarity(split)
    bench_scoring()
    print(f"\n(all in {time.perf_counter() - started:.0f} s; splits in {work})")
    if args.work is None:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
