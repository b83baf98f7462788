"""How real do the renders look, in numbers: luminance contrast (std of grey levels), detail (Canny
edge density) and colourfulness (mean HSV saturation) of centre crops of rendered frames against
the real corridor pair (tests/data/corridor, 160×120), per scene and condition. The acceptance for
corridor-long: each within 25% of the corridor's.

Run: .venv/bin/python benchmarks/image_stats.py [--work out/image-stats] [--scenes corridor-long,…]
Renders are cached in --work (a tour of each scene's world by day, at dusk and at night).
"""

from __future__ import annotations

import argparse
import glob
import json
from pathlib import Path

import cv2
import numpy as np

from topobench_sim.render.traversal import write_rendered_traversal
from topobench_sim.routes import RouteSpec, plan_route
from topobench_sim.world import Condition, GeodesicOracle, build_world, load_recipe

ROOT = Path(__file__).resolve().parents[1]
CORRIDOR = ROOT / "tests" / "data" / "corridor"
SIZE = (160, 120)  # the corridor's own frame size: every image is compared at it
CROP = 0.5  # the central half of each side: inside a fisheye's circle, away from its rim
TOLERANCE = 0.25
CONDITIONS = (Condition("day", seed=1), Condition("dusk", seed=2), Condition("night", moved=0.2, clutter=4, people=3, seed=3))


def centre_crop(img: np.ndarray) -> np.ndarray:
    """The image at the corridor's size, its central CROP × CROP part."""
    img = cv2.resize(img, SIZE, interpolation=cv2.INTER_AREA)
    h, w = img.shape[:2]
    dy, dx = int(h * (1 - CROP) / 2), int(w * (1 - CROP) / 2)
    return img[dy:h - dy, dx:w - dx]


def stats(img_bgr: np.ndarray) -> tuple[float, float, float]:
    """(luminance std in grey levels, Canny edge density, mean saturation 0–1) of one crop."""
    crop = centre_crop(img_bgr)
    grey = cv2.cvtColor(crop, cv2.COLOR_BGR2GRAY)
    edges = cv2.Canny(grey, 100, 200) > 0
    sat = cv2.cvtColor(crop, cv2.COLOR_BGR2HSV)[:, :, 1] / 255.0
    return float(grey.std()), float(edges.mean()), float(sat.mean())


def folder_stats(files: list[str]) -> np.ndarray:
    """Mean of the three statistics over image files."""
    return np.mean([stats(cv2.imread(f)) for f in files], axis=0)


def tour(world, oracle) -> tuple[str, ...]:
    """Every region once, nearest first from the first."""
    from topobench_sim.generate.units import tour as nearest

    ids = [r.id for r in world.plan.regions]
    return nearest(world, oracle, ids, ids[0])


def render_scene(name: str, work: Path) -> dict[str, list[str]]:
    """Frames of a tour of the scene's world under each condition (cached)."""
    out = {}
    recipe = load_recipe(name)
    world = oracle = None
    for cond in CONDITIONS:
        folder = work / f"{name}-{cond.lighting}"
        if not (folder / "frames.csv").is_file():
            if world is None:
                world = build_world(recipe)
                oracle = GeodesicOracle(world.free)
            route = plan_route(world, oracle, RouteSpec(tour(world, oracle), 0.7, seed=cond.seed))
            write_rendered_traversal(world, route, cond, folder, seed=cond.seed, progress=True)
        out[cond.lighting] = sorted(glob.glob(str(folder / "images" / "*.png")))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--work", type=Path, default=ROOT / "out" / "image-stats")
    ap.add_argument("--scenes", default="corridor-long,corridor-rooms,office-cubicles,apartment")
    args = ap.parse_args()
    real = folder_stats(sorted(glob.glob(str(CORRIDOR / "ref" / "*.jpg")) + glob.glob(str(CORRIDOR / "query" / "*.jpg"))))
    rows = [("real corridor (222 frames)", real)]
    for name in args.scenes.split(","):
        frames = render_scene(name, args.work)
        every = [f for fs in frames.values() for f in fs]
        rows.append((f"{name} (all {len(every)})", folder_stats(every)))
        for cond, fs in frames.items():
            rows.append((f"  {name} {cond}", folder_stats(fs)))
    print(f"centre crops ({CROP:.0%} of each side) at {SIZE[0]}×{SIZE[1]}; ratio to the real corridor in brackets")
    print(f"{'images':34s} {'luminance std':>20s} {'edge density':>20s} {'saturation':>20s}")
    for label, s in rows:
        cells = [f"{v:7.3f} ({v / r:4.2f})" for v, r in zip(s, real)]
        print(f"{label:34s} {cells[0]:>20s} {cells[1]:>20s} {cells[2]:>20s}")
    target = next(s for label, s in rows if label.startswith("corridor-long (all"))
    ok = [abs(v / r - 1) <= TOLERANCE for v, r in zip(target, real)]
    print(f"corridor-long within {TOLERANCE:.0%} of the real corridor: luminance std {ok[0]}, edge density {ok[1]}, "
          f"saturation {ok[2]}")
    (args.work / "stats.json").write_text(json.dumps({label.strip(): list(map(float, s)) for label, s in rows}, indent=2))


if __name__ == "__main__":
    main()
