"""`topobench generate`: a split at the requested ambiguity (synthetic), or rebuilt from a dataset (real recipes)."""

from __future__ import annotations

import argparse
from pathlib import Path

from topobench_sim.commands.common import EXECUTOR, QUIET, executor
from topobench_sim.errors import InputError

NAME = "generate"
HELP = "generate a split at a target ambiguity"
EXAMPLES = ("topobench generate demo --out out/demo/split --jobs 2",
            "RAY_ADDRESS=auto topobench generate topobench-sim --out /shared/sim --executor ray",
            "topobench generate real-openloris --data ~/data/openloris --out out/openloris",
            "topobench generate demo --match out/my-robot-split --out out/demo-matched --jobs 2")
DESCRIPTION = ("Render the worlds a generator recipe names (mapping tours that never enter each scene's\n"
               "unmapped wing, test tours that do), judge every candidate test window with the typing\n"
               "model (its vocabulary fitted on training worlds), keep those in the requested bands for validation\n"
               "and test roles that never share a place, and adjust twin fidelity in further rounds\n"
               "until the counts are filled. An interrupted run resumes when started again.\n"
               "--match SPLIT calibrates the split to a reference (say, mined from your robot's traversals):\n"
               "per type it has, quantile bands of its r or S⁻ with counts in its proportions, scaled to\n"
               "the recipe's total; a band that cannot be filled is reported, never widened.")
PARENTS = (EXECUTOR, QUIET)


def add_arguments(p: argparse.ArgumentParser) -> None:
    from topobench_sim.ambiguity.calibration import DEFAULT_BANDS

    p.add_argument("recipe", help="generator recipe: a path, or a shipped name (topobench recipes list)")
    p.add_argument("--out", type=Path, required=True, help="split folder")
    p.add_argument("--data", type=Path, default=None, help="downloaded dataset root, for generators/real-*.yaml recipes")
    p.add_argument("--match", type=Path, default=None, metavar="SPLIT",
                   help="calibrate to this reference split, typed with the recipe's model")
    p.add_argument("--match-bands", type=int, default=DEFAULT_BANDS, metavar="N", help="quantile bands per type for --match")
    p.add_argument("--force", action="store_true", help="discard an existing split and start over")


def run(args: argparse.Namespace) -> int:
    from topobench_sim.generate.pipeline import generate
    from topobench_sim.generate.real import generate_real, is_real_recipe
    from topobench_sim.report.stats import fragile_summary

    if is_real_recipe(args.recipe):
        if args.match is not None:
            raise InputError(args.recipe, "--match calibrates a synthetic split", "drop --match for a real recipe")
        result = generate_real(args.recipe, args.out, args.data, force=args.force, progress=not args.quiet)
        print("type  cases   val  test")
        for t, n in result["counts"].items():
            print(f"{t:<6}{n:>6}{result['by_role']['val'][t]:>6}{result['by_role']['test'][t]:>6}")
        for note in result["validation"]:
            print(f"  {note}")
        print(f"from {len(result['per_map'])} map(s) → {args.out}")
        return 0
    report = generate(args.recipe, args.out, executor=executor(args), force=args.force, progress=not args.quiet,
                      match=args.match, match_bands=args.match_bands)
    print("type  target  achieved")
    for t, n in report["target"].items():
        print(f"{t:<6}{n:>6}{report['achieved'][t]:>10}")
    if "match" in report:
        m = report["match"]
        filled = sum(b["achieved"] >= b["requested"] for b in m["strata"])
        print(f"calibrated to {m['split']}: {filled} of {len(m['strata'])} bands filled")
        for line in m["unfilled"]:
            print(f"  unfilled: {line}")
    print(f"roles per {report['role_unit']}; rounds: {len(report['rounds'])}; report: {args.out}/generation/report.md")
    print(fragile_summary(report))
    return 0
