"""Frames per second rendered for each shipped scene at 320×240 and 640×480 (pyrender, EGL).

Run: .venv/bin/python benchmarks/render.py [--frames 24]
"""

from __future__ import annotations

import argparse
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from topobench_sim.render import camera_model
from topobench_sim.render.pyrender_backend import PyrenderRenderer
from topobench_sim.routes import RouteSpec, plan_route
from topobench_sim.world import Condition, GeodesicOracle, build_world, load_recipe

SCENES = Path(__file__).resolve().parents[1] / "scenes"


def measure(path: Path, frames: int, sizes=((320, 240), (640, 480))) -> tuple[str, float, float, list[float]]:
    """(scene name, build s, scene set-up s, fps per size) for one scene recipe."""
    recipe = load_recipe(path)
    t0 = time.perf_counter()
    world = build_world(recipe)
    t_build = time.perf_counter() - t0
    regions = [r.id for r in world.plan.regions]
    route = plan_route(world, GeodesicOracle(world.free), RouteSpec((regions[0], regions[-1]), spacing=0.4))
    poses = np.column_stack([route.xy, np.full(len(route.xy), 1.3), route.yaw])[:frames]
    rates, t_scene = [], 0.0
    for w, h in sizes:
        cam = camera_model(replace(recipe.camera, width=w, height=h))
        t0 = time.perf_counter()
        renderer = PyrenderRenderer(world, Condition("day"), cam)
        t_scene = time.perf_counter() - t0
        renderer.render(poses[:2])  # warm-up: context and shader compilation
        t0 = time.perf_counter()
        renderer.render(poses)
        rates.append(len(poses) / (time.perf_counter() - t0))
    return recipe.name, t_build, t_scene, rates


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=24)
    args = ap.parse_args()
    print(f"{'scene':<18}{'build s':>9}{'scene s':>9}{'320×240 fps':>13}{'640×480 fps':>13}")
    for path in sorted(SCENES.glob("*.yaml")):
        name, t_build, t_scene, rates = measure(path, args.frames)
        print(f"{name:<18}{t_build:>9.2f}{t_scene:>9.2f}{rates[0]:>13.1f}{rates[1]:>13.1f}")


if __name__ == "__main__":
    main()
