"""`topobench stats`: the dataset table, the measured ambiguity, dropped windows, type agreement."""

from __future__ import annotations

import argparse
from pathlib import Path

from topobench_sim.commands.common import FORCE, QUIET, figure_formats

NAME = "stats"
HELP = "dataset table, ambiguity distribution and type agreement of splits"
EXAMPLES = ("topobench stats out/demo/split out/openloris-split --out out/stats",
            "topobench stats out/demo/split --agreement effnet-lite1-gem")
PARENTS = (FORCE, QUIET)


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("splits", type=Path, nargs="+")
    p.add_argument("--out", type=Path, default=None, help="folder for stats.md, ratios.png and factors.png")
    p.add_argument("--format", default="png", help="figure formats, comma-separated: png, pdf, svg")
    p.add_argument("--agreement", default=None, metavar="MODEL",
                   help="re-type every case with this second VPR model and print the type confusion")


def run(args: argparse.Namespace) -> int:
    from topobench_sim.report.stats import write_stats

    print(write_stats(args.splits, args.out, args.agreement, args.force, progress=not args.quiet,
                      formats=figure_formats(args.format)), end="")
    if args.out is not None:
        print(f"\nwrote {args.out}/stats.md, ratios, factors and one case of each type per split (cases-*)")
    return 0
