"""`topobench mine`: cases from real traversals by the reference rules."""

from __future__ import annotations

import argparse
from pathlib import Path

from topobench_sim.commands.common import FORCE, QUIET, names
from topobench_sim.errors import InputError
from topobench_sim.records import VARIANTS, MeasureParams
from topobench_sim.vpr.names import DEFAULT_MODEL

NAME = "mine"
HELP = "mine cases from real traversals (reference rules)"
EXAMPLES = ("topobench mine data/office1-1 data/office1-2 data/office1-3 --out out/office-split --t2 0.5",)
DESCRIPTION = ("Keyframe by similarity (≤ 0.8), judge every test window by the window kernel (ground truth\n"
               "from poses: 1.5 m and 90°; novel: every test keyframe > 3 m from the map; revisits\n"
               "recognisable at T2), and make an A.O. case from each revisit window by deleting from the\n"
               "map every mapping keyframe within 3 m of its test keyframes.")
PARENTS = (FORCE, QUIET)


SETTINGS = ("indoor", "outdoor")


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("map", type=Path, help="the mapping traversal")
    p.add_argument("tests", type=Path, nargs="+", help="test traversals of the same environment")
    p.add_argument("--out", type=Path, required=True, help="split folder")
    p.add_argument("--model", default=DEFAULT_MODEL, help="reference (typing) VPR model")
    p.add_argument("--vocabulary", type=Path, default=None, help="a VLAD model's vocabulary .npz fitted on training "
                   "traversals (`topobench vpr vocabulary`; default: fit on the map)")
    p.add_argument("--whitening", type=Path, default=None, help="another model's whitening .npz fitted on training "
                   "traversals (`topobench vpr whiten`; default: fit on the map)")
    p.add_argument("--t2", type=float, default=MeasureParams.t2, help="similarity that makes a revisit recognisable (0.35 or 0.5)")
    p.add_argument("--L", type=int, default=MeasureParams.L, help="test keyframes per case")
    p.add_argument("--stride", type=int, default=2, help="keyframes between consecutive test windows")
    p.add_argument("--variants", default=",".join(VARIANTS), help="comma-separated: " + ", ".join(VARIANTS))
    p.add_argument("--d", type=float, default=3.0, help="success radius in metres (indoor 3)")
    p.add_argument("--setting", choices=SETTINGS, default=SETTINGS[0])
    p.add_argument("--seed", type=int, default=0, help="seed of the validation roles")


def run(args: argparse.Namespace) -> int:
    from topobench_sim.ambiguity.mining import WindowPlan
    from topobench_sim.mine import mine

    variants = tuple(names(args.variants))
    bad = [v for v in variants if v not in VARIANTS] or ([] if variants else ["(none)"])
    if bad:
        raise InputError("--variants", f"unknown variant {bad[0]!r}", f"use {', '.join(VARIANTS)}")
    split = mine(args.map, args.tests, args.out, model=args.model, whitening=args.whitening,
                 vocabulary=args.vocabulary,
                 params=MeasureParams(L=args.L, t2=args.t2), plan=WindowPlan(stride=args.stride, variants=variants),
                 d=args.d, setting=args.setting, seed=args.seed, force=args.force, progress=not args.quiet)
    from topobench_sim.ambiguity.roles import role_counts
    from topobench_sim.io.generation_report import read_generation_report

    counts = split.recipe["counts"]
    print(f"{len(split.cases)} cases ({', '.join(f'{t} {n}' for t, n in counts.items())}) → {args.out}")
    for role, by_type in role_counts(split.cases).items():
        print(f"  {role:<5}" + ", ".join(f"{t} {n}" for t, n in by_type.items()))
    for note in read_generation_report(args.out).details.get("validation", []):
        print(f"  {note}")
    return 0
