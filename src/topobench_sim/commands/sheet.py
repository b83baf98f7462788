"""`topobench sheet`: a contact sheet of a traversal's frames."""

from __future__ import annotations

import argparse
from pathlib import Path

from topobench_sim.commands.common import FORCE

NAME = "sheet"
HELP = "contact sheet of a traversal's frames"
EXAMPLES = ("topobench sheet out/trav/corridor-dusk --out sheet.png",)
PARENTS = (FORCE,)


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("traversal", type=Path, help="traversal folder (synthetic or imported)")
    p.add_argument("--out", type=Path, required=True, help="PNG to write")
    p.add_argument("--frames", type=int, default=12, help="frames on the sheet")


def run(args: argparse.Namespace) -> int:
    from topobench_sim.report.sheets import contact_sheet

    print(f"wrote {contact_sheet(args.traversal, args.out, n=args.frames, force=args.force)}")
    return 0
