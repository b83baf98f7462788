"""`topobench recipes copy NAME DIR`: a shipped recipe (and the scenes a generator names) to edit."""

from __future__ import annotations

import argparse
from pathlib import Path

from topobench_sim.commands.common import FORCE

NAME = "copy"
HELP = "copy a shipped recipe into a folder to start your own"
EXAMPLES = ("topobench recipes copy demo my-recipes/", "topobench generate my-recipes/demo.yaml --out out/mine")
PARENTS = (FORCE,)


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("name", help="a shipped recipe (topobench recipes list)")
    p.add_argument("dest", type=Path, help="folder to copy it into")


def run(args: argparse.Namespace) -> int:
    from topobench_sim.recipes import copy_recipe

    for path in copy_recipe(args.name, args.dest, args.force):
        print(f"wrote {path}")
    return 0
