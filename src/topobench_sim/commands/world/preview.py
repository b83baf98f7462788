"""`topobench world preview`: the top-down map of a world, with a route."""

from __future__ import annotations

import argparse
from pathlib import Path

from topobench_sim.commands.common import FORCE
from topobench_sim.commands.world import motion_arguments, motion_of, route_arguments, route_spec

NAME = "preview"
HELP = "top-down map with regions, twins, the unmapped wing and a route"
EXAMPLES = ("topobench world preview scenes/office-cubicles.yaml --route cubicle-0-3,cubicle-1-4 --out map.png",
            "topobench world preview corridor-rooms --route room-0,corridor-0,corridor-3,room-7 --test-motion "
            "--out drive.png")
PARENTS = (FORCE,)


def add_arguments(p: argparse.ArgumentParser) -> None:
    route_arguments(p, False)
    motion_arguments(p)
    p.add_argument("--out", type=Path, required=True, help="PNG to write")


def run(args: argparse.Namespace) -> int:
    from topobench_sim.report.maps import preview_map

    preview_map(args.recipe, route_spec(args) if args.route else None, args.out, args.force, motion_of(args))
    print(f"wrote {args.out}")
    return 0
