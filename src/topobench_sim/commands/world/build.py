"""`topobench world build`: a world from its recipe — world.glb, world.json, map.png."""

from __future__ import annotations

import argparse
from pathlib import Path

from topobench_sim.commands.common import FORCE

NAME = "build"
HELP = "build a world: .glb, summary and map"
EXAMPLES = ("topobench world build scenes/corridor-rooms.yaml --out out/corridor",)
PARENTS = (FORCE,)


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("recipe", help="scene recipe: a path, or a shipped name (topobench recipes list)")
    p.add_argument("--out", type=Path, required=True, help="folder for world.glb, world.json, map.png")


def run(args: argparse.Namespace) -> int:
    from topobench_sim.report.maps import write_world_folder
    from topobench_sim.world import build_world, load_recipe

    world = build_world(load_recipe(args.recipe))
    write_world_folder(world, args.out, args.force)
    print(f"{world.recipe.name}: {len(world.plan.regions)} regions, {len(world.elements)} objects, "
          f"{len(world.materials)} materials, {len(world.recipe.twins)} twins → {args.out}/world.glb, world.json, map.png")
    return 0
