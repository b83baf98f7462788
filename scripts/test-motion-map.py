"""A test tour driven as a second robot would (routes/motion.py) beside its world's mapping tour, as
generation tours them: what docs/generation.md shows.

  .venv/bin/python scripts/test-motion-map.py --out docs/images/test-motion.png

The demo recipe's first world of corridor-rooms (round 0), its test tour driven with the default
`test_motion` block; the whole plan, and a window on one stretch where both tours pass.
"""

from __future__ import annotations

import argparse
from dataclasses import replace
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    """Draw the two maps."""
    from topobench_sim.generate.pipeline import _round_plans
    from topobench_sim.generate.recipe import load_generator
    from topobench_sim.generate.units import unit_route, variant_recipe
    from topobench_sim.report.maps import world_map
    from topobench_sim.routes.motion import TestMotion
    from topobench_sim.world import build_world, load_recipe

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scene", default="corridor-rooms")
    ap.add_argument("--window", default="8,2,22,10", help="x0,y0,x1,y1 of the close-up (m)")
    ap.add_argument("--out", type=Path, required=True)
    args = ap.parse_args()
    recipe = replace(load_generator(ROOT / "generators" / "demo.yaml"), test_motion=TestMotion())
    scenes = [(str(p), load_recipe(p)) for p in recipe.scenes if load_recipe(p).name == args.scene]
    _, units, _ = _round_plans(recipe, scenes, 0, "as-is", Path("/tmp/unused"))
    world = build_world(variant_recipe(load_recipe(Path(units[0].scene)), units[0].world_seed, "as-is"))
    mapping, test = unit_route(world, units[0]), unit_route(world, units[1])
    routes = [(f"mapping tour: planned line, every {recipe.spacing:g} m ({len(mapping.xy)} keyframes)",
               mapping.xy, mapping.yaw),
              (f"test tour, driven: {len(test.xy)} keyframes, 0.3–1.2 m apart, in {test.t[-1]:.0f} s",
               test.xy, test.yaw)]
    name = f"{world.recipe.name}, seed {world.recipe.seed}"
    world_map(world, args.out, routes, title=f"{name}: a test tour driven as a second robot would")
    window = tuple(float(v) for v in args.window.split(","))
    world_map(world, args.out.with_name(args.out.stem + "-close" + args.out.suffix), routes,
              title=f"{name}, x {window[0]:g}–{window[2]:g} m: keyframes and where each camera looks", window=window)
    print(f"wrote {args.out} and its close-up")


if __name__ == "__main__":
    main()
