"""`topobench embed`: descriptors of a split or a traversal, cached per image hash."""

from __future__ import annotations

import argparse
from pathlib import Path

from topobench_sim.commands.common import QUIET
from topobench_sim.vpr.names import DEFAULT_MODEL

NAME = "embed"
HELP = "compute (or reuse) descriptors of a split or traversal"
EXAMPLES = ("topobench embed out/demo/split --model effnet-lite0-gem",
            "topobench embed traversals/office-day --model seqslam")
DESCRIPTION = ("Embed every frame of a split's traversals (or of one traversal) with a VPR model.\n"
               "Rows are cached per image hash under descriptors/<model-id>/ and reused.")
PARENTS = (QUIET,)


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("path", type=Path, help="split folder or traversal folder")
    p.add_argument("--model", default=DEFAULT_MODEL, help="model name (topobench vpr list) or path to an .onnx")
    p.add_argument("--whitening", type=Path, default=None, help="whitening .npz from `topobench vpr whiten`")
    p.add_argument("--vocabulary", type=Path, default=None, help="a VLAD model's vocabulary .npz from "
                   "`topobench vpr vocabulary`")
    p.add_argument("--batch", type=int, default=8, help="images per inference batch (8: the typing model reaches 40 img/s on 2 cores, benchmarks/vpr.py)")


def run(args: argparse.Namespace) -> int:
    from topobench_sim.vpr.split_models import embed_named

    from topobench_sim.errors import InputError

    if args.whitening is not None and args.vocabulary is not None:
        raise InputError("--vocabulary", "give a whitening or a vocabulary, not both")
    model_id, rows, n, folder = embed_named(args.path, args.model, args.whitening or args.vocabulary, args.batch,
                                            progress=not args.quiet)
    print(f"{model_id}: {rows} descriptors of {n} traversal(s) in {folder}")
    return 0
