"""How far descriptors, similarities and case measures move when the same images are embedded with
other CPU kernels: onnxruntime threads, graph optimisation and batch size, numpy and OpenBLAS without
AVX-512, and the whole process on an emulated CPU (qemu-user: Haswell, AVX2 and FMA kernels
throughout; Nehalem, SSE4.2 without FMA), as on another processor. The tolerance `topobench verify`
allows (docs/protocol.md, "Reproducing a split") is chosen from these numbers.

Run: .venv/bin/python benchmarks/numeric_drift.py out/demo/split [--env ENV] [--emulated 24]
(about 15 minutes on 2 cores: each variant embeds one environment's two traversals in a fresh
process; the emulated ones embed `--emulated` frames, at about 12 s a frame. They need qemu-x86_64:
apt-get install qemu-user; skipped without it.)

Each variant is compared with the default run (onnxruntime's default session, batch 4, as
`topobench generate` embeds): the largest change of one descriptor component, the largest
1 − cosine of a row to its default row (float64), the largest change of a similarity between a test
and a map frame, and — for variants that embed the whole traversals — of every case's S⁺, S⁻ and r
re-derived with the window kernel, and whether any case changes type. Last, whether the whitening
refitted in that process on the split's stored training descriptors is the same transform (the
typing model's id hashes it). "one grey level" adds 1 to one pixel of every image: the smallest
change of the input, for scale.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

NO_AVX512 = "AVX512F AVX512CD AVX512_KNL AVX512_KNM AVX512_SKX AVX512_CLX AVX512_CNL AVX512_ICL AVX512_SPR"
# name → (environment, command prefix, session settings, batch, whole traversals?)
VARIANTS: dict[str, tuple[dict, list[str], dict, int, bool]] = {
    "default": ({}, [], {}, 4, True),
    "onnxruntime 1 thread": ({}, [], {"threads": 1}, 4, True),
    "graph optimisation off": ({}, [], {"opt": "disable"}, 4, True),
    "graph optimisation basic": ({}, [], {"opt": "basic"}, 4, True),
    "batch 1": ({}, [], {}, 1, True),
    "numpy + OpenBLAS without AVX-512": ({"NPY_DISABLE_CPU_FEATURES": NO_AVX512, "OPENBLAS_CORETYPE": "Haswell"},
                                         [], {}, 4, True),
    "one grey level": ({}, [], {"pixel": 1}, 4, True),
    "emulated Haswell (qemu)": ({}, ["qemu-x86_64", "-cpu", "Haswell"], {}, 4, False),
    "emulated Nehalem (qemu)": ({}, ["qemu-x86_64", "-cpu", "Nehalem"], {}, 4, False),
}


def _child(args: argparse.Namespace) -> None:
    """Embed the requested frames with one variant's settings; write base and whitened rows."""
    import onnxruntime as ort

    from topobench_sim.io.split import read_split
    from topobench_sim.io.traversal import read_frames
    from topobench_sim.vpr import get_model
    from topobench_sim.vpr.images import load_rgb
    from topobench_sim.vpr.onnx_model import OnnxModel
    from topobench_sim.vpr.split_models import whitening_path
    from topobench_sim.vpr.whitening import fit_whitening, load_whitening

    spec = json.loads(args.child)
    split_dir = Path(spec["split"])
    split = read_split(split_dir)
    stock = get_model(split.recipe["model"])
    opts = ort.SessionOptions()
    if spec["settings"].get("threads"):
        opts.intra_op_num_threads = spec["settings"]["threads"]
    level = {"disable": ort.GraphOptimizationLevel.ORT_DISABLE_ALL,
             "basic": ort.GraphOptimizationLevel.ORT_ENABLE_BASIC}.get(spec["settings"].get("opt"))
    if level is not None:
        opts.graph_optimization_level = level
    model = OnnxModel(stock.path, stock.sidecar, stock.name, model_id=stock.id, options=opts)
    whitening = load_whitening(whitening_path(split_dir, stock.id))
    out = {}
    for name, rows in spec["rows"].items():
        folder = split_dir / "traversals" / name
        frames = read_frames(folder / "frames.csv", check_images=False)
        images = [load_rgb(folder / frames[i].image) for i in rows]
        if spec["settings"].get("pixel"):
            for im in images:
                im[0, 0, 0] = im[0, 0, 0] + 1 if im[0, 0, 0] < 255 else 254
        base = np.concatenate([model.embed(images[a:a + spec["batch"]], batch=spec["batch"])
                               for a in range(0, len(images), spec["batch"])])
        out[f"base/{name}"], out[f"white/{name}"] = base, whitening.apply(base)
    train = sorted((split_dir / "training" / "descriptors" / stock.id).glob("*.npy"))
    refit = fit_whitening(np.concatenate([np.load(t) for t in train]), whitening.dim, stock.id)
    out["refit/mean"], out["refit/proj"] = refit.mean, refit.proj
    np.savez(spec["out"], **out)


def _run_variant(name: str, split: Path, rows: dict[str, list[int]], work: Path) -> dict[str, np.ndarray] | None:
    env, prefix, settings, batch, _ = VARIANTS[name]
    if prefix and shutil.which(prefix[0]) is None:
        print(f"  {name}: skipped ({prefix[0]} not installed)", file=sys.stderr)
        return None
    out = work / f"{len(list(work.iterdir()))}.npz"
    spec = {"split": str(split), "rows": rows, "settings": settings, "batch": batch, "out": str(out)}
    cmd = [*prefix, sys.executable, __file__, "--child", json.dumps(spec)]
    subprocess.run(cmd, check=True, env={**os.environ, **env}, stderr=subprocess.DEVNULL if prefix else None)
    with np.load(out) as z:
        return {k: z[k] for k in z.files}


def _one_minus_cos(a: np.ndarray, b: np.ndarray) -> float:
    a, b = a.astype(np.float64), b.astype(np.float64)
    cos = np.sum(a * b, axis=1) / (np.linalg.norm(a, axis=1) * np.linalg.norm(b, axis=1))
    return float(np.max(1.0 - cos))


def _case_measures(cases, split_dir: Path, white: dict[str, np.ndarray], params) -> dict[str, tuple]:
    """(type, S⁺, S⁻, r) of each case re-derived by the window kernel on these descriptors."""
    from topobench_sim.ambiguity.rederive import rederive
    from topobench_sim.io.split_view import traversal_poses

    poses = traversal_poses(split_dir, sorted(white))
    out = {}
    for c in cases:
        v = rederive(c, poses, white, params.measure)
        m = v.measure
        out[c.id] = (v.type, *(None if m is None else (m.s_plus, m.s_minus, m.ratio)))
    return out


def _largest(a: dict[str, tuple], b: dict[str, tuple], k: int) -> float:
    diffs = [abs(a[c][k] - b[c][k]) for c in a if a[c][k] is not None and b[c][k] is not None]
    return max(diffs, default=0.0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("split", type=Path, nargs="?", default=Path("out/demo/split"))
    ap.add_argument("--env", default=None, help="the environment whose traversals are embedded (default: most cases)")
    ap.add_argument("--emulated", type=int, default=24, help="frames embedded under qemu (0: skip that variant)")
    ap.add_argument("--only", action="append", default=None, help="run only this variant (repeatable)")
    ap.add_argument("--child", default=None, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        return _child(args)

    from collections import Counter

    from topobench_sim.io.split import read_split
    from topobench_sim.io.traversal import read_frames

    split = read_split(args.split)
    env = args.env or Counter(c.env for c in split.cases).most_common(1)[0][0]
    cases = [c for c in split.cases if c.env == env]
    names = sorted({r.traversal for c in cases for r in (c.map, c.intermediate, c.test) if r.frames})
    counts = {n: len(read_frames(args.split / "traversals" / n / "frames.csv", check_images=False)) for n in names}
    whole = {n: list(range(k)) for n, k in counts.items()}
    # The emulated run embeds a few frames of each traversal, spread along it.
    few = {n: [int(i) for i in np.linspace(0, k - 1, max(2, args.emulated // len(names)))] for n, k in counts.items()}
    print(f"{args.split}: environment {env}, {len(cases)} cases, traversals "
          + ", ".join(f"{n} ({k} frames)" for n, k in counts.items()), flush=True)
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        ref = _run_variant("default", args.split, whole, work)
        from topobench_sim.io.descriptors import read_descriptors

        stored = all(np.array_equal(ref[f"white/{n}"], read_descriptors(args.split, split.params.model, n)[0])
                     for n in names)
        print(f"the default run gives the split's stored typing descriptors bit for bit: {'yes' if stored else 'no'}")
        ref_cases = _case_measures(cases, args.split, {n: ref[f"white/{n}"] for n in names}, split.params)
        print("\n| variant | frames | identical rows | max |Δ| base | max 1−cos base | max |Δ| whitened | "
              "max 1−cos whitened | max |Δ sim| | max |Δ S⁺| | max |Δ S⁻| | max |Δ r| | types changed | "
              "whitening refit |")
        print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
        for name in list(VARIANTS)[1:]:
            if (name.startswith("emulated") and args.emulated <= 0) or (args.only and name not in args.only):
                continue
            rows = whole if VARIANTS[name][4] else few
            got = _run_variant(name, args.split, rows, work)
            if got is None:
                continue
            pick = {n: np.asarray(rows[n]) for n in names}
            base_a = np.concatenate([ref[f"base/{n}"][pick[n]] for n in names])
            base_b = np.concatenate([got[f"base/{n}"] for n in names])
            white_a = {n: ref[f"white/{n}"][pick[n]] for n in names}
            white_b = {n: got[f"white/{n}"] for n in names}
            wa, wb = np.concatenate(list(white_a.values())), np.concatenate(list(white_b.values()))
            same = int(np.sum(np.all(base_a == base_b, axis=1)))
            test, ref_map = cases[0].test.traversal, cases[0].map.traversal
            sim_a = white_a[test].astype(np.float64) @ white_a[ref_map].astype(np.float64).T
            sim_b = white_b[test].astype(np.float64) @ white_b[ref_map].astype(np.float64).T
            cells = [name, str(len(base_a)), f"{same}/{len(base_a)}", f"{np.max(np.abs(base_a - base_b)):.1e}",
                     f"{_one_minus_cos(base_a, base_b):.1e}", f"{np.max(np.abs(wa - wb)):.1e}",
                     f"{_one_minus_cos(wa, wb):.1e}", f"{np.max(np.abs(sim_a - sim_b)):.1e}"]
            if VARIANTS[name][4]:
                got_cases = _case_measures(cases, args.split, white_b, split.params)
                flips = [f"{c}: {ref_cases[c][0]} → {got_cases[c][0]}" for c in ref_cases
                         if ref_cases[c][0] != got_cases[c][0]]
                cells += [f"{_largest(ref_cases, got_cases, k):.1e}" for k in (1, 2, 3)]
                cells.append(f"{len(flips)} of {len(cases)}" + (f" ({'; '.join(flips)})" if flips else ""))
            else:
                cells += ["—", "—", "—", "—"]
            moved = sum(int(np.sum(ref[k] != got[k])) for k in ("refit/mean", "refit/proj"))
            size = ref["refit/mean"].size + ref["refit/proj"].size
            cells.append("the same" if moved == 0 else f"{moved} of {size} values differ")
            print("| " + " | ".join(cells) + " |", flush=True)


if __name__ == "__main__":
    main()
