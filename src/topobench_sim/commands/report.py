"""`topobench report`: runs side by side — Table II, curves, an HTML page with the worst failures."""

from __future__ import annotations

import argparse
from pathlib import Path

from topobench_sim.commands.common import FORCE, figure_formats

NAME = "report"
HELP = "compare runs: one table, one set of curves, an HTML page"
EXAMPLES = ("topobench report out/demo/run out/other-run --out out/report",)
PARENTS = (FORCE,)


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("runs", type=Path, nargs="+", help="run folders written by evaluate")
    p.add_argument("--out", type=Path, required=True, help="folder for index.html, table.md, table.tex, curves.png")
    p.add_argument("--title", default="TOPO-Bench-Sim report")
    p.add_argument("--worst", type=int, default=4, help="failures shown per mapper")
    p.add_argument("--format", default="png", help="figure formats, comma-separated: png, pdf, svg")


def run(args: argparse.Namespace) -> int:
    from topobench_sim.report.compare import write_report

    table, strips = write_report(args.runs, args.out, args.title, args.worst, args.force, figure_formats(args.format))
    print(table, end="")
    print(f"\nwrote {args.out}/index.html, table.md, table.tex, curves, ambiguity, factors and {strips} failure strips")
    return 0
