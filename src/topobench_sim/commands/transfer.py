"""`topobench transfer`: does a mapper's result on one run's cases hold on another's, at equal measured ambiguity?"""

from __future__ import annotations

import argparse
from pathlib import Path

from topobench_sim.commands.common import FORCE, QUIET, figure_formats
from topobench_sim.errors import InputError
from topobench_sim.records import AMBIGUITY, NUMERIC_FACTORS

NAME = "transfer"
HELP = "compare two runs at equal measured ambiguity (synthetic against real)"
EXAMPLES = ("topobench transfer out/sim-run out/robot-run --out out/transfer",
            "topobench transfer out/sim-run out/robot-run --r-edges 0,0.7,0.9,1.1,inf --s-edges 0.35,0.6,1",
            "topobench transfer out/sim-run out/robot-run --bin-by aliased_extent --edges 0,1,3,9")
DESCRIPTION = ("For every mapper both runs scored, at BLA_max and L_A.O.@90: test cases of each run in bins\n"
               "of measured ambiguity (r = S⁻/S⁺ for revisits, S⁻ for A.O.), k/n with 95% Jeffreys\n"
               "intervals side by side and a verdict per bin (agree: the intervals overlap; differ; too\n"
               "few: n < 5 in either run), once with each run at its own operating points and once with\n"
               "A's thresholds applied to B's cases (where B has no validation cases of a type, only the\n"
               "second); the share of bins that agree, and Kendall's τ-b between the mappers' orderings by\n"
               "BLA and by each type's accuracy. Runs whose splits were typed by different models are\n"
               "refused unless --retype re-types B's cases with A's model. --bin-by FACTOR bins by one of\n"
               "the cases' difficulty factors instead (revisits and A.O. still apart), with default edges\n"
               "per factor that --edges replaces.")
PARENTS = (FORCE, QUIET)


def _edges(text: str | None, option: str) -> tuple[float, ...] | None:
    if text is None:
        return None
    try:
        return tuple(float(x) for x in text.split(",") if x.strip())
    except ValueError:
        raise InputError(option, f"expected comma-separated numbers, got {text!r}", "e.g. 0,0.5,0.9,1,inf") from None


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("run_a", type=Path, help="run folder A (say, synthetic: where the thresholds were tuned)")
    p.add_argument("run_b", type=Path, help="run folder B (say, your robot's real traversals)")
    p.add_argument("--out", type=Path, default=None, help="folder for transfer.json, transfer.md, transfer.png")
    p.add_argument("--r-edges", default=None, help="bin edges of r for revisits (default 0,0.5,0.7,α,1,1.25,inf)")
    p.add_argument("--s-edges", default=None, help="bin edges of S⁻ for A.O. (default τ_a,0.5,0.65,0.8,1)")
    p.add_argument("--bin-by", default=AMBIGUITY, choices=(AMBIGUITY,) + NUMERIC_FACTORS,
                   help="what bins the cases: measured ambiguity (r, S⁻; the default) or a difficulty factor")
    p.add_argument("--edges", default=None,
                   help="bin edges of the factor --bin-by names (defaults: aliased_extent 0,1,2,3,5,L−L_a+1; "
                        "lateral_m 0,0.1,0.25,0.5,1,1.5; yaw_deg 0,5,15,30,60,90; spacing_ratio 0,0.8,0.95,1.05,1.25,inf)")
    p.add_argument("--retype", action="store_true", help="re-type B's test cases with A's typing model")
    p.add_argument("--format", default="png", help="figure formats, comma-separated: png, pdf, svg")


def run(args: argparse.Namespace) -> int:
    from topobench_sim.report.transfer import transfer, transfer_markdown, write_transfer
    from topobench_sim.scoring.bins import given_edges

    r, s = _edges(args.r_edges, "--r-edges"), _edges(args.s_edges, "--s-edges")
    factor = _edges(args.edges, "--edges")
    if args.bin_by == AMBIGUITY and factor is not None:
        raise InputError("--edges", "gives the edges of a factor", "pass --bin-by FACTOR, or --r-edges/--s-edges")
    if args.bin_by != AMBIGUITY and (r is not None or s is not None):
        raise InputError("--r-edges" if r is not None else "--s-edges", f"bins ambiguity, not {args.bin_by}",
                         "pass --edges for the factor's edges")
    try:
        edges = given_edges(r, s, args.bin_by, factor)
    except ValueError as exc:
        option = "--edges" if factor is not None else "--r-edges" if r is not None else "--s-edges"
        raise InputError(option, str(exc), "give ascending edges") from None
    formats = figure_formats(args.format)
    result = transfer(args.run_a, args.run_b, edges=edges, retype=args.retype, progress=not args.quiet, by=args.bin_by)
    print(transfer_markdown(result), end="")
    if args.out is not None:
        write_transfer(result, args.out, args.force, formats)
        print(f"\nwrote {args.out}/transfer.json, transfer.md and transfer.png")
    return 0
