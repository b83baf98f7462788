"""`topobench world render`: a traversal rendered along a route under a condition."""

from __future__ import annotations

import argparse
from pathlib import Path

from topobench_sim.commands.common import FORCE, QUIET
from topobench_sim.commands.world import motion_arguments, motion_of, route_arguments, route_spec

NAME = "render"
HELP = "render a traversal along a route"
EXAMPLES = ("topobench world render corridor-rooms --route room-0,corridor-1,room-5 --condition dusk "
            "--out out/trav/corridor-dusk",
            "topobench world render corridor-long --route room-0,corridor-3 --condition night --people 3 --out out/trav/night",
            "topobench world render corridor-rooms --route room-0,corridor-0,corridor-3,room-7 --test-motion --seed 2 "
            "--out out/trav/test-robot",
            "topobench world render office-storeys --route s0/room-0,s0/core,s1/core,s1/room-0 --out out/trav/floors")
PARENTS = (FORCE, QUIET)


def add_arguments(p: argparse.ArgumentParser) -> None:
    from topobench_sim.render.backends import RENDERERS
    from topobench_sim.world.conditions import LIGHTING_PRESETS

    route_arguments(p, True)
    motion_arguments(p)
    p.add_argument("--condition", default="day", choices=tuple(LIGHTING_PRESETS), help="lighting preset")
    p.add_argument("--intensity", type=float, default=1.0, help="scale of all light")
    p.add_argument("--moved", type=float, default=0.0, help="share of movable objects shifted")
    p.add_argument("--clutter", type=int, default=0, help="clutter objects added (small models in a catalog world)")
    p.add_argument("--people", type=int, default=0, help="people standing beside the route (catalog worlds)")
    p.add_argument("--renderer", default=RENDERERS[0], choices=RENDERERS)
    p.add_argument("--out", type=Path, required=True, help="traversal folder to write")


def run(args: argparse.Namespace) -> int:
    from topobench_sim.render.traversal import render_traversal
    from topobench_sim.world.conditions import Condition

    cond = Condition(lighting=args.condition, intensity=args.intensity, moved=args.moved, clutter=args.clutter,
                     seed=args.seed, people=args.people)
    route = render_traversal(args.recipe, route_spec(args), cond, args.out, backend=args.renderer, force=args.force,
                             progress=not args.quiet, motion=motion_of(args))
    took = "" if route.t is None else f" in {route.t[-1]:.0f} s"
    print(f"{len(route.xy)} keyframes over {route.s[-1]:.1f} m{took} → {args.out}")
    return 0
