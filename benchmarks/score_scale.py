"""Why do real same places score lower than rendered ones? The mapping model's same-place and unrelated
scores on held-out rendered worlds, with the renders as the recipes draw them and through the real
corridor's kind of camera (smaller, grey, a fisheye), beside the real corridor pair (docs/vpr.md,
"Same places: camera or viewpoint?").

Run: .venv/bin/python benchmarks/score_scale.py [--work out/score-scale]
The held-out worlds are benchmarks/vpr_quality.py's (its scenes at seed + 20014, toured by day and at
night with moved objects and clutter from the other end). Each camera variant fits its own vocabulary
on its day tours, as a split does on its own domain. Same-place pairs are cross-condition pairs within
1.5 m and 40° ("loose", vpr_quality's) and within 0.5 m and 15° ("tight"); unrelated pairs > 6 m apart.
The corridor's pairs are (i, i) of its two traversals against |i − j| ≥ 10.
"""

from __future__ import annotations

import argparse
import shutil
from pathlib import Path

import numpy as np

import vpr_quality as vq
from topobench_sim.io.traversal import read_frames
from topobench_sim.render.lens import Lens
from topobench_sim.vpr.split_models import VOCABULARY_FRAMES, spread
from topobench_sim.vpr.whitening import same_place_pairs

TOURS = (vq.TOURS[0], vq.TOURS[2])  # day (the map) and night from the other end
CONFIGS = ((7, (126, 168), 32, "dinov2s-b7-vlad, the mapping model"), (6, (140, 182), 16, "dinov2s-b6-vlad, the typing model"))


def render_fisheye(work: Path, fov: float = 180.0, circle: float = 1.0) -> list[Path]:
    """The held-out worlds through an equidistant fisheye at 160×120 (the corridor's image size), unless
    on disk: by default 180° with its circle touching top and bottom; the corridor's own is wider than
    the frame (corridor-long draws it at 185°, circle 1.25)."""
    label = "fisheye" if (fov, circle) == (180.0, 1.0) else f"fisheye-{fov:g}-{circle:g}"
    camera = {"width": 160, "height": 120, "lens": Lens("fisheye", fov, circle=circle)}
    return vq.render_worlds(work, vq.HELDOUT_OFFSET, TOURS, camera, label)


def degraded(dirs: list[Path], work: Path, small: bool, grey: bool) -> list[Path]:
    """Copies of rendered traversals shrunk to 160×120 (area-averaged) and/or made grey, unless on disk."""
    import cv2

    label = "-".join(x for x, on in (("small", small), ("grey", grey)) if on)
    out_dirs = []
    for src in dirs:
        dst = work / label / src.name
        out_dirs.append(dst)
        if (dst / "frames.csv").is_file():
            continue
        for f in read_frames(src / "frames.csv", check_images=False):
            im = cv2.imread(str(src / f.image))
            if small:
                im = cv2.resize(im, (160, 120), interpolation=cv2.INTER_AREA)
            if grey:
                im = cv2.cvtColor(cv2.cvtColor(im, cv2.COLOR_BGR2GRAY), cv2.COLOR_GRAY2BGR)
            (dst / f.image).parent.mkdir(parents=True, exist_ok=True)
            cv2.imwrite(str(dst / f.image), im)
        shutil.copy(src / "frames.csv", dst / "frames.csv")  # last: a folder with frames.csv is complete
    return out_dirs


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--work", type=Path, default=vq.ROOT / "out" / "score-scale")
    args = ap.parse_args()
    work = args.work
    rendered = vq.render_worlds(work, vq.HELDOUT_OFFSET, TOURS)
    variants = {"as rendered (320×240, 75° radial)": rendered,
                "160×120": degraded(rendered, work, True, False),
                "grey": degraded(rendered, work, False, True),
                "160×120 grey": degraded(rendered, work, True, True),
                "160×120 fisheye 180°, circle 1.0": render_fisheye(work),
                "160×120 fisheye 185°, circle 1.25 (the corridor's kind)": render_fisheye(work, 185.0, 1.25)}
    images = {"corridor-ref": sorted((vq.CORRIDOR / "ref").glob("*.jpg")),
              "corridor-query": sorted((vq.CORRIDOR / "query").glob("*.jpg"))}
    for i, dirs in enumerate(variants.values()):
        day = [p for d in dirs if d.name.endswith("-day") for p in vq._paths(d)]
        images[f"v{i}-day"] = [day[j] for j in spread(len(day), VOCABULARY_FRAMES)]
        images[f"v{i}-all"] = [p for d in dirs for p in vq._paths(d)]
    (work / "facets").mkdir(parents=True, exist_ok=True)
    pairs = vq.corridor_pairs(111)
    for block, size, k, label in CONFIGS:
        f = {n: v[block] for n, v in vq.facet_pass(work, [block], size, images).items()}
        print(f"\n{label} (block {block}, {size[0]}×{size[1]}, k {k}; vocabulary seed 0)")
        print("| images | R@1 ±1 | same (loose) | same (tight) | unrelated |\n|---|---|---|---|---|")
        v = vq._vocab(f["corridor-ref"], k, 0)
        r, q = vq._vlad_all(f["corridor-ref"], v), vq._vlad_all(f["corridor-query"], v)
        s = np.sum(q[pairs[:, 0]] * r[pairs[:, 1]], axis=1)
        print(f"| real corridor (map vocabulary) | {vq.recall_at_1(q, r, 1):.2f} | {s[:100].mean():.3f} (i, i) | — | "
              f"{s[100:].mean():.3f} |")
        for i, (name, dirs) in enumerate(variants.items()):
            syn = vq.Synthetic.read(dirs)
            loose, diff = syn.pairs()
            tight, _ = same_place_pairs(syn.xy, syn.yaw, syn.condition, syn.world, 0.5, 15.0, vq.FAR_M)
            d = vq._vlad_all(f[f"v{i}-all"], vq._vocab(f[f"v{i}-day"], k, 0))
            print(f"| held-out renders, {name} | {vq.synthetic_recall(syn, d):.2f} | {vq.mean_cos(d, loose):.3f} | "
                  f"{vq.mean_cos(d, tight):.3f} | {vq.mean_cos(d, diff):.3f} |", flush=True)
        print(f"(pairs: loose {len(loose)}, tight {len(tight)}, unrelated {len(diff)})")


if __name__ == "__main__":
    main()
