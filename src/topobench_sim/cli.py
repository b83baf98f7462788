"""The `topobench` command: parses arguments, calls the library, prints. Bad input exits 2 with one line."""

from __future__ import annotations

import argparse
import json
import logging
import sys
import time
from pathlib import Path

from topobench_sim import __version__
from topobench_sim.errors import InputError

log = logging.getLogger("topobench_sim")


class _Formatter(argparse.RawDescriptionHelpFormatter, argparse.ArgumentDefaultsHelpFormatter):
    pass


def _cmd_score(args: argparse.Namespace) -> int:
    from topobench_sim.report.tables import summary_markdown
    from topobench_sim.score import score_file, write_score_run

    started = time.time()
    summary = score_file(args.file, args.split)
    if args.out is not None:
        write_score_run(summary, args.file, args.out, args.split, force=args.force, started=started)
    if args.json:
        print(json.dumps(summary.to_json(), indent=2))
    else:
        print(summary_markdown(summary), end="")
        if args.out is not None:
            print(f"\nwrote {args.out}/results.json, sweep.csv, table.md")
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of every subcommand, each with an example in its help."""
    parser = argparse.ArgumentParser(
        prog="topobench", formatter_class=_Formatter,
        description="Benchmark topological mappers under perceptual aliasing.",
        epilog="example:\n  topobench score tests/data/example-split/outcomes.csv")
    parser.add_argument("--version", action="version", version=f"topobench {__version__}")
    parser.add_argument("-v", "--verbose", action="store_true", help="log progress details")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser(
        "score", formatter_class=_Formatter,
        help="score outcomes or predictions produced by any mapper",
        description=(
            "Score a CSV of outcomes (case_id,type,success[,role,tau]) or, with --split, of\n"
            "predictions (case_id,tau,prediction) against a split's ground truth. Prints accuracy\n"
            "per type with 95% Jeffreys intervals and BLA; for a τ sweep also the operating points\n"
            "L_A.O.@0.90, L_A.O.@0.99 and BLA_max (chosen on val cases, applied to test cases)."),
        epilog=("examples:\n"
                "  topobench score outcomes.csv\n"
                "  topobench score tests/data/example-split/predictions.csv --split tests/data/example-split\n"
                "  topobench score outcomes.csv --json > scores.json"))
    p.add_argument("file", type=Path, help="outcomes or predictions CSV")
    p.add_argument("--split", type=Path, default=None, help="split folder, for a predictions CSV")
    p.add_argument("--json", action="store_true", help="print one JSON object (schema: docs/score-json.md)")
    p.add_argument("--out", type=Path, default=None, help="also write a run folder (results.json, sweep.csv, table.md)")
    p.add_argument("--force", action="store_true", help="overwrite --out if it exists")
    p.set_defaults(func=_cmd_score)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of the console script."""
    parser = build_parser()
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.INFO if args.verbose else logging.WARNING,
                        format="%(levelname)s %(name)s: %(message)s")
    try:
        return args.func(args)
    except InputError as exc:
        print(f"topobench: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("topobench: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
