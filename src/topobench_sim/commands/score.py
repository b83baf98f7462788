"""`topobench score`: outcomes or predictions produced anywhere → figures (and a run folder)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from topobench_sim.commands.common import FORCE

NAME = "score"
HELP = "score outcomes or predictions produced by any mapper"
EXAMPLES = ("topobench score outcomes.csv",
            "topobench score tests/data/example-split/predictions.csv --split tests/data/example-split",
            "topobench score outcomes.csv --json > scores.json")
DESCRIPTION = ("Score a CSV of outcomes (case_id,type,success[,role,tau]) or, with --split, of\n"
               "predictions (case_id,tau,prediction) against a split's ground truth. Prints accuracy\n"
               "per type with 95% Jeffreys intervals and BLA; for a τ sweep also the operating points\n"
               "L_A.O.@0.90, L_A.O.@0.99 and BLA_max (chosen on val cases, applied to test cases);\n"
               "--out writes the per-τ sweep too.")
PARENTS = (FORCE,)


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("file", type=Path, help="outcomes or predictions CSV")
    p.add_argument("--split", type=Path, default=None, help="split folder, for a predictions CSV")
    p.add_argument("--json", action="store_true", help="print one JSON object (schema: docs/score-json.md)")
    p.add_argument("--out", type=Path, default=None, help="also write a run folder (results.json, sweep.csv, table.md)")


def run(args: argparse.Namespace) -> int:
    from topobench_sim.report.tables import summary_markdown
    from topobench_sim.score_files import score_file, write_score_run

    summary = score_file(args.file, args.split)
    if args.out is not None:
        write_score_run(summary, args.file, args.out, args.split, force=args.force)
    if args.json:
        print(json.dumps(summary.to_json(), indent=2))
    else:
        print(summary_markdown(summary, sweep=False), end="")
        if args.out is not None:
            print(f"\nwrote {args.out}/results.json, sweep.csv, table.md (with the per-τ sweep)")
        elif summary.sweep:
            print("\nthe per-τ sweep: --out DIR writes it to sweep.csv and table.md, --json prints it")
    return 0
