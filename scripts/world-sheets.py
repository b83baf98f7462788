"""Contact sheets of each shipped scene before and after the realistic worlds (issue 20), beside
frames of the real corridor pair: what docs/worlds.md shows.

  # the strips of the code on PYTHONPATH (its own shipped scenes), by day, along a tour of each world
  .venv/bin/python scripts/world-sheets.py strips --label after --out out/sheets
  git worktree add /tmp/old 20da2e5 && PYTHONPATH=/tmp/old/src .venv/bin/python scripts/world-sheets.py strips --label before --out out/sheets
  # one sheet per scene: real corridor, before, after
  .venv/bin/python scripts/world-sheets.py compose --out out/sheets --docs docs/images

Only APIs both versions have are used (build_world, plan_route, write_rendered_traversal, tour).
"""

from __future__ import annotations

import argparse
import glob
import tempfile
from pathlib import Path

import cv2
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
SCENES = ("corridor-long", "corridor-rooms", "office-cubicles", "apartment")
N, TILE = 6, (240, 180)


def strips(label: str, out: Path) -> None:
    """One strip of N frames per scene, by day, along a tour of every region of its world."""
    from topobench_sim.generate.units import tour
    from topobench_sim.render.traversal import write_rendered_traversal
    from topobench_sim.routes import RouteSpec, plan_route
    from topobench_sim.world import Condition, GeodesicOracle, build_world, load_recipe

    out.mkdir(parents=True, exist_ok=True)
    for name in SCENES:
        world = build_world(load_recipe(name))
        oracle = GeodesicOracle(world.free)
        ids = [r.id for r in world.plan.regions]
        route = plan_route(world, oracle, RouteSpec(tour(world, oracle, ids, ids[0]), 1.0, seed=1))
        with tempfile.TemporaryDirectory() as tmp:
            write_rendered_traversal(world, route, Condition("day"), Path(tmp) / "t", seed=1)
            files = sorted(glob.glob(str(Path(tmp) / "t" / "images" / "*.png")))
            pick = [files[i] for i in np.linspace(len(files) * 0.05, len(files) * 0.95, N).astype(int)]
            row = np.concatenate([cv2.resize(cv2.imread(f), TILE, interpolation=cv2.INTER_AREA) for f in pick], axis=1)
        cv2.imwrite(str(out / f"{name}-{label}.png"), row)
        print(f"{name}: {len(files)} frames, strip → {out / f'{name}-{label}.png'}")


def _label(img: np.ndarray, text: str) -> np.ndarray:
    bar = np.full((22, img.shape[1], 3), 255, np.uint8)
    cv2.putText(bar, text, (6, 16), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (20, 20, 20), 1, cv2.LINE_AA)
    return np.concatenate([bar, img], axis=0)


def compose(out: Path, docs: Path) -> None:
    """Per scene: the real corridor's frames, the strip before, the strip after."""
    real = sorted(glob.glob(str(ROOT / "tests" / "data" / "corridor" / "ref" / "*.jpg")))
    pick = [real[i] for i in np.linspace(5, len(real) - 6, N).astype(int)]
    real_row = np.concatenate([cv2.resize(cv2.imread(f), TILE, interpolation=cv2.INTER_CUBIC) for f in pick], axis=1)
    docs.mkdir(parents=True, exist_ok=True)
    for name in SCENES:
        rows = [_label(real_row, "real: the Milford corridor pair (tests/data/corridor), 160×120, upscaled")]
        for label, text in (("before", "before: boxes and procedural textures, flat-shaded pinhole renders"),
                            ("after", "after: Sweet Home 3D models and textures, baked light, the scene's camera")):
            strip = cv2.imread(str(out / f"{name}-{label}.png"))
            if strip is not None:
                rows.append(_label(strip, f"{name} {text}"))
        target = docs / f"worlds-{name}.jpg"  # JPEG: photographs and renders, a quarter of a PNG's bytes
        cv2.imwrite(str(target), np.concatenate(rows, axis=0), [cv2.IMWRITE_JPEG_QUALITY, 90])
        print(f"{name}: sheet → {target}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("step", choices=("strips", "compose"))
    ap.add_argument("--label", default="after")
    ap.add_argument("--out", type=Path, default=ROOT / "out" / "sheets")
    ap.add_argument("--docs", type=Path, default=ROOT / "docs" / "images")
    args = ap.parse_args()
    strips(args.label, args.out) if args.step == "strips" else compose(args.out, args.docs)


if __name__ == "__main__":
    main()
