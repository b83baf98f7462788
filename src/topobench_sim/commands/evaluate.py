"""`topobench evaluate`: run mappers over splits (one pass over each τ grid) and score them."""

from __future__ import annotations

import argparse
from pathlib import Path

from topobench_sim.commands.common import EXECUTOR, FORCE, QUIET, executor, figure_formats, names
from topobench_sim.errors import InputError

NAME = "evaluate"
HELP = "run mappers over splits and score them"
EXAMPLES = ("topobench evaluate out/demo/split --suite topobench --out out/demo/run --jobs 2",
            "topobench evaluate out/demo/split --suite topobench --mappers gm,pbu --out out/run2",
            "topobench evaluate out/demo/split --out out/run3 --executor ray",
            "topobench evaluate out/demo/split --stream my-mapper.csv --out out/mine --format png,pdf",
            "topobench evaluate out/demo/split --predictions mine.csv --out out/mine")
DESCRIPTION = ("Run the baselines (a suite, or --mappers) and/or score what an external mapper wrote —\n"
               "a per-keyframe score stream (the accept-and-hold rule is applied here over the τ grid)\n"
               "or per-τ predictions — over one or more splits, one pass over each mapper's τ grid, and\n"
               "write the run folder: results.json, sweep.csv, predictions/, table.md, table.tex,\n"
               "curves and accuracy against ambiguity. The learned mappers see a different VPR model\n"
               "than the one that typed the split.")
PARENTS = (EXECUTOR, FORCE, QUIET)


DEFAULT_SUITE = "topobench"  # the shipped suite, by name


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("splits", type=Path, nargs="+", help="split folders; their cases are scored together")
    p.add_argument("--suite", default=None, help="evaluation suite: a path or a shipped name (when neither --mappers, "
                   f"--predictions nor --stream is given: {DEFAULT_SUITE})")
    p.add_argument("--mappers", default=None, help="comma-separated mapper names: with a suite, those of its mappers "
                   "(a name it lacks runs with default parameters); alone, these with default parameters")
    p.add_argument("--model", default=None, help="VPR model the learned mappers see (default: the suite's; "
                   "'reference': the split's typing model)")
    p.add_argument("--predictions", type=Path, default=None, help="CSV case_id,tau,prediction from an external mapper")
    p.add_argument("--stream", type=Path, default=None,
                   help="per-keyframe scores case_id,frame,node,score (CSV or JSONL) from an external mapper")
    p.add_argument("--graphs", type=Path, default=None, help="with --stream: CSV case_id,a,b of each case's graph")
    p.add_argument("--score-range", default=None, metavar="LO,HI",
                   help="with --stream: the mapper's score range, for the τ grid (default: its scores' range)")
    p.add_argument("--format", default="png", help="figure formats, comma-separated: png, pdf, svg")
    p.add_argument("--out", type=Path, required=True, help="run folder")


def _range(text: str | None) -> tuple[float, float] | None:
    if text is None:
        return None
    try:
        lo, hi = (float(v) for v in text.split(","))
    except ValueError:
        raise InputError("--score-range", f"expected LO,HI, got {text!r}", "e.g. --score-range 0,1") from None
    if not lo < hi:
        raise InputError("--score-range", f"LO must be below HI, got {text!r}")
    return lo, hi


def run(args: argparse.Namespace) -> int:
    from topobench_sim.evaluation import evaluate, load_suite
    from topobench_sim.report.tables import table_ii_markdown

    mappers = names(args.mappers)
    suite = load_suite(args.suite) if args.suite else None
    if suite is None and not mappers and args.predictions is None and args.stream is None:
        suite = load_suite(DEFAULT_SUITE)
    doc = evaluate(args.splits, args.out, suite=suite, mappers=mappers, model=args.model, predictions=args.predictions,
                   stream=args.stream, graphs=args.graphs, score_range=_range(args.score_range),
                   executor=executor(args), force=args.force,
                   progress=not args.quiet, formats=figure_formats(args.format))
    print(table_ii_markdown(doc), end="")
    print(f"\nwrote {args.out}/results.json, sweep.csv, predictions/, table.md, table.tex, curves.png")
    return 0
