"""Render a route through a world under a condition and write it as a Traversal folder."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from topobench_sim.extras import require
from topobench_sim.records import Frame
from topobench_sim.render.backends import get_renderer
from topobench_sim.render.base import camera_description, camera_model, camera_poses  # noqa: F401 (re-exported)
from topobench_sim.render.writing import write_frames
from topobench_sim.routes.plan import Route
from topobench_sim.world.build import World
from topobench_sim.world.conditions import Condition

SPEED = 0.6  # m/s: timestamps are travelled distance over a walking robot's speed (a driven tour has its own)


def render_route(world: World, route: Route, condition: Condition, backend: str = "pyrender",
                 progress: bool = False, chunk: int = 16, seed: int = 0) -> tuple[list[np.ndarray], dict]:
    """The camera's images of every keyframe of a route — rendered through its lens, then through
    its sensor (exposure with lag, motion blur along each step, noise, vignetting, JPEG; seeded per
    frame from `seed`) — and the camera's description for meta.json."""
    from tqdm import tqdm

    from topobench_sim.render.camera import CameraPipeline
    from topobench_sim.routes.plan import relative_step

    require("sim", "rendering")
    cam = camera_model(world.recipe.camera)
    renderer = get_renderer(backend, world, condition, cam, route.xy if route.trace is None else route.trace)
    k = cam.intrinsics
    sensor = CameraPipeline(cam.effects, cam.lens, k.width, k.height, seed)
    poses = camera_poses(route, cam.height_m)
    images: list[np.ndarray] = []
    bar = tqdm(total=len(poses), desc="render", unit="frame", disable=None if progress else True, leave=False)
    for start in range(0, len(poses), chunk):
        for i, img in enumerate(renderer.render(poses[start:start + chunk]), start):
            step = (0.0, 0.0, 0.0) if i == 0 else relative_step(route.xy[i - 1], route.yaw[i - 1], route.xy[i], route.yaw[i])
            dt = 0.0 if i == 0 else float(route.s[i] - route.s[i - 1]) / SPEED if route.t is None \
                else float(route.t[i] - route.t[i - 1])
            images.append(sensor.process(img, i, step, dt))
        bar.update(min(chunk, len(poses) - start))
    bar.close()
    return images, camera_description(sensor, route)


def timestamps(route: Route) -> np.ndarray:
    """Each keyframe's time (s): the route's own (a driven tour's, at its keyframe rate), or travelled
    distance over the mapping robot's SPEED."""
    return np.asarray(route.s, float) / SPEED if route.t is None else np.asarray(route.t, float)


def route_frames(route: Route, height_m: float) -> tuple[Frame, ...]:
    """The frames.csv rows of a route's keyframes (at stored precision; the camera `height_m` where
    the route has no height of its own)."""
    times = timestamps(route)
    z = height_m if route.height is None else route.height
    return tuple(Frame(index=i, t=round(float(times[i]), 6), image=f"images/{i:06d}.png",
                       x=round(float(route.xy[i, 0]), 6), y=round(float(route.xy[i, 1]), 6), z=z,
                       yaw=round(float(route.yaw[i]), 6), s=round(float(route.s[i]), 6)) for i in range(len(route.xy)))


def write_rendered_traversal(world: World, route: Route, condition: Condition, out: Path, *, name: str | None = None,
                             backend: str = "pyrender", seed: int = 0, force: bool = False,
                             progress: bool = False) -> Path:
    """Render and write `out/` = frames.csv, images/, meta.json; returns `out`. (Odometry is not stored:
    every split derives it from the poses with its own noise model, for synthetic and real data alike.)"""
    out = Path(out)
    images, camera = render_route(world, route, condition, backend, progress, seed=seed)
    cam = camera_model(world.recipe.camera)
    frames = route_frames(route, cam.height_m)
    return write_frames(out, [world], frames, images, camera, condition, backend, name, force)


def render_traversal(recipe_path: Path, spec, condition: Condition, out: Path, *, backend: str = "pyrender",
                     force: bool = False, progress: bool = True, motion=None) -> Route:
    """`topobench world render`: build the recipe's world (a building, for several storeys), plan the
    route — or drive it as a test robot would, given a `motion` (routes/motion.py TestMotion) — and
    write the traversal; returns the route (its planar keyframes)."""
    from topobench_sim.routes.motion import drive_route
    from topobench_sim.routes.plan import plan_route
    from topobench_sim.world import GeodesicOracle, build_world, load_recipe

    recipe = load_recipe(recipe_path)
    if recipe.storeys > 1:  # waypoints s<k>/<region>: through the building's floors, riding its lift
        from topobench_sim.render.storeys import write_storey_traversal
        from topobench_sim.routes.storeys import plan_storey_route
        from topobench_sim.world.storeys import build_building

        building = build_building(recipe)
        sroute = plan_storey_route(building, spec, motion)
        write_storey_traversal(building, sroute, condition, out, backend=backend, seed=spec.seed, force=force,
                               progress=progress)
        return sroute.route
    world = build_world(recipe)
    oracle = GeodesicOracle(world.free)
    route = plan_route(world, oracle, spec) if motion is None else drive_route(world, oracle, spec, motion)
    write_rendered_traversal(world, route, condition, out, backend=backend, seed=spec.seed, force=force,
                             progress=progress)
    return route
