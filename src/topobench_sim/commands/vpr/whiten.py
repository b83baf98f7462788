"""`topobench vpr whiten`: PCA whitening fitted on traversals that are not evaluated."""

from __future__ import annotations

import argparse
from pathlib import Path

from topobench_sim.commands.common import FORCE, QUIET
from topobench_sim.vpr.names import DEFAULT_MODEL

NAME = "whiten"
HELP = "fit PCA whitening on training traversals"
EXAMPLES = ("topobench vpr whiten train/traversals/a train/traversals/b --out w.npz",)
DESCRIPTION = "Fit mean removal and PCA whitening on traversals that are NOT evaluated."
PARENTS = (FORCE, QUIET)


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("paths", type=Path, nargs="+", help="training splits or traversals")
    p.add_argument("--model", default=DEFAULT_MODEL)
    p.add_argument("--dim", type=int, default=64, help="output dimensions")
    p.add_argument("--out", type=Path, required=True, help="whitening .npz to write")


def run(args: argparse.Namespace) -> int:
    from topobench_sim.vpr.split_models import fit_whitening_file

    w, n = fit_whitening_file(args.paths, args.model, args.dim, args.out, force=args.force, progress=not args.quiet)
    print(f"whitening {w.base_id}+{w.tag}-{w.digest} fitted on {n} frames → {args.out}")
    return 0
