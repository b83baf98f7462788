"""`topobench evaluate`: run mappers over splits (one pass over each τ grid) and score them."""

from __future__ import annotations

import argparse
from pathlib import Path

from topobench_sim.commands.common import EXECUTOR, FORCE, QUIET, executor, names

NAME = "evaluate"
HELP = "run mappers over splits and score them"
EXAMPLES = ("topobench evaluate out/demo/split --suite eval/topobench.yaml --out out/demo/run",
            "topobench evaluate out/demo/split --mappers gm,pbu --out out/run2 --jobs 2",
            "topobench evaluate out/demo/split --out out/run3 --executor ray",
            "topobench evaluate out/demo/split --predictions mine.csv --out out/mine")
DESCRIPTION = ("Run the baselines (a suite, or --mappers) and/or score an external predictions\n"
               "file over one or more splits, one pass over each mapper's τ grid, and write the\n"
               "run folder: results.json, sweep.csv, predictions/, table.md, table.tex, curves.png.\n"
               "The learned mappers see a different VPR model than the one that typed the split.")
PARENTS = (EXECUTOR, FORCE, QUIET)


DEFAULT_SUITE = Path("eval/topobench.yaml")


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("splits", type=Path, nargs="+")
    p.add_argument("--suite", type=Path, default=None, help=f"evaluation suite (default {DEFAULT_SUITE})")
    p.add_argument("--mappers", default=None, help="comma-separated mapper names instead of (or besides) a suite")
    p.add_argument("--model", default=None, help="VPR model the learned mappers see (default: the suite's; "
                   "'reference': the split's typing model)")
    p.add_argument("--predictions", type=Path, default=None, help="CSV case_id,tau,prediction from an external mapper")
    p.add_argument("--out", type=Path, required=True, help="run folder")


def run(args: argparse.Namespace) -> int:
    from topobench_sim.evaluate import evaluate, load_suite
    from topobench_sim.report.tables import table_ii_markdown

    mappers = names(args.mappers)
    suite = load_suite(args.suite) if args.suite else None
    if suite is None and not mappers and args.predictions is None:
        suite = load_suite(DEFAULT_SUITE)
    doc = evaluate(args.splits, args.out, suite=suite, mappers=mappers, model=args.model, predictions=args.predictions,
                   executor=executor(args), force=args.force, progress=not args.quiet)
    print(table_ii_markdown(doc), end="")
    print(f"\nwrote {args.out}/results.json, sweep.csv, predictions/, table.md, table.tex, curves.png")
    return 0
