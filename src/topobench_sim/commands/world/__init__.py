"""`topobench world …`: synthetic worlds."""

import argparse

HELP = "synthetic worlds: build, render, preview"


def route_arguments(p: argparse.ArgumentParser, required: bool) -> None:
    """A scene recipe and a route through its world."""
    p.add_argument("recipe", help="scene recipe: a path, or a shipped name (topobench recipes list)")
    p.add_argument("--route", required=required, default=None,
                   help="waypoints: region ids separated by commas (room-0,corridor-1,room-5), or points 'x,y;x,y'")
    p.add_argument("--spacing", type=float, default=0.5, help="keyframe spacing in metres of travel")
    p.add_argument("--seed", type=int, default=0, help="seed of heading jitter and condition")


def route_spec(args: argparse.Namespace):
    """The RouteSpec the route options describe."""
    from topobench_sim.routes import RouteSpec

    sep = ";" if ";" in args.route else ","
    return RouteSpec(tuple(w.strip() for w in args.route.split(sep) if w.strip()), spacing=args.spacing, seed=args.seed)
