"""Make FAB-MAP's default codebook (src/topobench_sim/mappers/data/fabmap-orb-default.npz and its
.json manifest), which `FabMap.fit(None)` uses on splits without training traversals.

It renders the training tour of every scene of the full benchmark (the topobench-sim generator's)
exactly as `topobench generate` renders a split's training traversals (`generate.pipeline.training_unit`:
the world at the scene's seed + TRAIN_SEED_OFFSET, a tour of all its regions, storey by storey in a
building, the map condition), with 0 for the seed of its draws where a split uses its recipe's, and
learns the codebook from them with `FabMap.learn`, the code path of `FabMap.fit`. Same inputs, same
bytes: the .npz has fixed timestamps and order, so a re-run with the same renderer reproduces it (the
manifest's sha256 says which file `fit` accepts; docs/baselines.md). Our own renders: CC0-1.0.

Run: .venv/bin/python scripts/make-fabmap-codebook.py [--work DIR] [--out FILE.npz]
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
import tempfile
import time
from pathlib import Path

import cv2

from topobench_sim.generate.pipeline import TRAIN_SEED_OFFSET, training_unit
from topobench_sim.generate.recipe import ConditionSpec, load_generator
from topobench_sim.generate.units import RenderUnit, run_unit
from topobench_sim.io.descriptors import image_sha256
from topobench_sim.io.traversal import read_frames
from topobench_sim.mappers.base import ImageSource, TrainingData
from topobench_sim.mappers.fabmap import DEFAULT_CODEBOOK, FabMap, codebook_bytes
from topobench_sim.vpr.images import load_rgb
from topobench_sim.world import load_recipe

ROOT = Path(__file__).resolve().parents[1]
CONDITION = ConditionSpec("day")  # the shipped generators' map condition
CONDITION_SEED = 0
SPACING = 0.75                    # the generators' keyframe spacing (0.5 m) × 1.5, as for training traversals


def training_units(scenes: list[Path], work: Path) -> list[RenderUnit]:
    """One training tour per scene, as the generation pipeline plans it."""
    recipes = [(str(path), load_recipe(path)) for path in scenes]
    return [training_unit(path, scene, CONDITION, CONDITION_SEED, SPACING, work / f"{scene.name}-train")
            for path, scene in recipes]


def training_data(folders: list[Path]) -> TrainingData:
    """The rendered traversals' images, in traversal then frame order, as FabMap.fit receives them."""
    paths = [f / fr.image for f in folders for fr in read_frames(f / "frames.csv", check_images=False)]
    return TrainingData(tuple(image_sha256(p) for p in paths), ImageSource(lambda k: load_rgb(paths[k]), len(paths)))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scenes", nargs="*", type=Path, default=sorted(load_generator("topobench-sim").scenes),
                    help="scene recipes (default: the full benchmark's, topobench-sim's)")
    ap.add_argument("--work", type=Path, help="keep the rendered traversals here (re-used when present)")
    ap.add_argument("--out", type=Path, default=ROOT / "src/topobench_sim/mappers/data" / DEFAULT_CODEBOOK)
    args = ap.parse_args()
    started = time.time()
    with tempfile.TemporaryDirectory() as tmp:
        work = args.work or Path(tmp)
        units = training_units(args.scenes, work)
        folders = [Path(run_unit(u)) for u in units]
        rendered = time.time()
        training = training_data(folders)
        mapper = FabMap()
        cb = mapper.learn(training)
    meta = {"made_by": "scripts/make-fabmap-codebook.py", "licence": "CC0-1.0",
            "scenes": [p.stem for p in args.scenes], "seed_offset": TRAIN_SEED_OFFSET,
            "condition": CONDITION.lighting, "condition_seed": CONDITION_SEED, "spacing_m": SPACING,
            "images": len(training.images), "images_used": len(cb.train_z), "training_digest": training.digest(),
            "words": len(cb.vocab), "radius": mapper.radius,
            "orb": {"features": 500, "scale": 1.2, "levels": 8}, "opencv": cv2.__version__}
    data = codebook_bytes(cb, meta)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_bytes(data)
    sha = hashlib.sha256(data).hexdigest()
    manifest = {"file": args.out.name, "sha256": sha, "bytes": len(data), **meta}
    args.out.with_suffix(".json").write_text(json.dumps(manifest, indent=2, sort_keys=True) + "\n")
    print(f"{args.out}: {len(cb.vocab)} words from {len(cb.train_z)} of {len(training.images)} training images, "
          f"{len(data) / 1024:.0f} KiB, sha256 {sha[:16]}… (render {rendered - started:.0f} s, "
          f"learn {time.time() - rendered:.0f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
