"""`topobench vpr agreement`: do different models find the same image pairs alike?"""

from __future__ import annotations

import argparse
from pathlib import Path

from topobench_sim.commands.common import FORCE, QUIET, names

NAME = "agreement"
HELP = "correlation of models' similarity scores"
EXAMPLES = ("topobench vpr agreement pairs.csv --models effnet-lite0-gem,seqslam --out agree/",)
DESCRIPTION = ("The paper's model-agreement analysis: Pearson correlation of each pair of\n"
               "models' cosine similarities over the same image pairs, and their mean.")
PARENTS = (FORCE, QUIET)


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("pairs", type=Path, help="CSV with columns image_a,image_b (relative to the CSV)")
    p.add_argument("--models", required=True, help="comma-separated model names or .onnx paths")
    p.add_argument("--out", type=Path, default=None, help="folder for agreement.md, scores.csv, agreement.png")


def run(args: argparse.Namespace) -> int:
    from topobench_sim.report.agreement import write_agreement
    from topobench_sim.report.tables import agreement_table
    from topobench_sim.vpr import get_model
    from topobench_sim.vpr.agreement import agreement, read_pairs

    result = agreement([get_model(n) for n in names(args.models)], read_pairs(args.pairs), progress=not args.quiet)
    print(agreement_table(result))
    if args.out is not None:
        write_agreement(result, args.out, args.force)
        print(f"\nwrote {args.out}/agreement.md, scores.csv, agreement.png")
    return 0
