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


def motion_arguments(p: argparse.ArgumentParser) -> None:
    """Driving the route as a second robot would (the test tours of a generated split)."""
    p.add_argument("--test-motion", nargs="?", const="", default=None, metavar="GENERATOR",
                   help="drive the route as a test robot would: beside the planned line, at a varying speed, "
                        "looking around, keyframes at a fixed rate (--spacing then does not apply; docs/generation.md); "
                        "alone with the defaults, or with the test_motion block of a generator recipe (a path, or a "
                        "shipped name)")


def motion_of(args: argparse.Namespace):
    """The TestMotion the option asks for (None: along the planned line, as a mapping tour)."""
    if args.test_motion is None:
        return None
    from topobench_sim.generate.recipe import load_test_motion
    from topobench_sim.routes.motion import TestMotion

    return TestMotion() if args.test_motion == "" else load_test_motion(args.test_motion)
