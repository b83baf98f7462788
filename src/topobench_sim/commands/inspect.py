"""`topobench inspect`: a Rerun recording of a case, or of every failure of a run."""

from __future__ import annotations

import argparse
from pathlib import Path

from topobench_sim.commands.common import FORCE
from topobench_sim.errors import InputError

NAME = "inspect"
HELP = "Rerun recording of a case or of all failures"
EXAMPLES = ("topobench inspect out/demo/run --case office-cubicles-dusk-00041-loop --mapper gm --out case.rrd",
            "topobench inspect out/demo/run --failures --mapper pbu --op ao@0.90 --out failures.rrd")
DESCRIPTION = ("Re-run a mapper on a case at an operating point and record, step by step, the\n"
               "map and its graph, the test path, the test image beside the predicted, true and\n"
               "distractor keyframes, similarity against τ, and the decisions. Open the .rrd with\n"
               "the Rerun viewer (`rerun FILE.rrd`) or use --spawn.")
PARENTS = (FORCE,)


def add_arguments(p: argparse.ArgumentParser) -> None:
    from topobench_sim.scoring.summary import OPERATING_POINTS

    p.add_argument("run", type=Path, help="run folder written by evaluate")
    p.add_argument("--case", default=None, help="case id")
    p.add_argument("--failures", action="store_true", help="every failed test case, grouped by type")
    p.add_argument("--mapper", default=None, help="mapper of the run (default: the first)")
    p.add_argument("--op", default="bla_max", choices=OPERATING_POINTS, help="operating point")
    p.add_argument("--tau", type=float, default=None, help="a threshold instead of an operating point")
    p.add_argument("--out", type=Path, default=None, help=".rrd file to write")
    p.add_argument("--spawn", action="store_true", help="open the Rerun viewer instead")


def run(args: argparse.Namespace) -> int:
    from topobench_sim.io.atomic import refuse_overwrite
    from topobench_sim.viz.inspect import inspect_case, inspect_failures

    if args.out is not None:
        refuse_overwrite(args.out, args.force)
    if args.failures:
        path, n = inspect_failures(args.run, args.out, mapper=args.mapper, op=args.op, tau=args.tau, spawn=args.spawn)
        print(f"{n} failures → {path or 'viewer'}")
    elif args.case:
        path = inspect_case(args.run, args.case, args.out, mapper=args.mapper, op=args.op, tau=args.tau, spawn=args.spawn)
        print(f"wrote {path}" if path else "sent to the viewer")
    else:
        raise InputError(args.run, "nothing to inspect", "pass --case ID or --failures")
    return 0
