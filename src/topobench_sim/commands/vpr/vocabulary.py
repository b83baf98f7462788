"""`topobench vpr vocabulary`: the VLAD vocabulary of a patch model, fitted on traversals that are not evaluated."""

from __future__ import annotations

import argparse
from pathlib import Path

from topobench_sim.commands.common import FORCE, QUIET
from topobench_sim.vpr.names import DEFAULT_MODEL

NAME = "vocabulary"
HELP = "fit a VLAD vocabulary on training traversals"
EXAMPLES = ("topobench vpr vocabulary out/robot-map --model dinov2s-b6-vlad --k 16 --out vocab.npz",
            "topobench mine out/robot-map out/robot-test --vocabulary vocab.npz --out out/robot")
DESCRIPTION = ("Fit the k cluster centres of a VLAD model (AnyLoc: the value facets of a DINOv2 block)\n"
               "with seeded k-means on the patches of traversals that are NOT evaluated: a domain's own\n"
               "images (a dataset's training traversals, or the map). The file's digest enters the model id.")
PARENTS = (FORCE, QUIET)


def add_arguments(p: argparse.ArgumentParser) -> None:
    from topobench_sim.vpr.split_models import VOCABULARY_FRAMES, VOCABULARY_SEED

    p.add_argument("paths", type=Path, nargs="+", help="training splits or traversals")
    p.add_argument("--model", default=DEFAULT_MODEL, help="a VLAD model (topobench vpr list)")
    p.add_argument("--k", type=int, default=None, help="cluster centres (default: the model's own)")
    p.add_argument("--max-frames", type=int, default=VOCABULARY_FRAMES, help="frames fitted on at most, evenly spread")
    p.add_argument("--seed", type=int, default=VOCABULARY_SEED, help="k-means++ seed")
    p.add_argument("--out", type=Path, required=True, help="vocabulary .npz to write")


def run(args: argparse.Namespace) -> int:
    from topobench_sim.vpr.split_models import fit_vocabulary_file

    v = fit_vocabulary_file(args.paths, args.model, args.k, args.out, force=args.force, max_frames=args.max_frames,
                            seed=args.seed, progress=not args.quiet)
    print(f"vocabulary {v.base_id}+{v.tag}-{v.digest} fitted on {v.frames} frames → {args.out}")
    return 0
