"""Render a route through a building of several storeys (routes/storeys.py): one renderer (one
pyrender scene) per storey, and one for the lift car with its doors shut, each made when first
needed; the frames of a run on one storey (or in the shut car) render in that scene, through one
camera whose sensor state (exposure lag, noise seeds) runs on across the whole route. A driven test
tour's camera stands at its own height and pitch throughout, in the car too (it is the same robot).

A ride's frames render inside the car world: the same car on every floor, so what the camera sees
between the doors closing and opening does not say which floor it is on. The camera stands at
its mounting height above the floor of the scene it renders in (every storey's floor is at z = 0
in its own scene); frames.csv's z is that storey's base plus the camera's height.

Conditions keep their clutter and people off each storey's keyframes, or off its stretch of a driven
tour's line (its trace)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from topobench_sim.extras import require
from topobench_sim.records import Frame
from topobench_sim.render.backends import get_renderer
from topobench_sim.render.base import camera_description, camera_model, camera_poses
from topobench_sim.render.writing import write_frames
from topobench_sim.routes.plan import relative_step
from topobench_sim.routes.storeys import StoreyRoute
from topobench_sim.world.conditions import Condition


def scene_runs(route: StoreyRoute) -> list[tuple[object, int, int]]:
    """Consecutive keyframes that render in one scene: (scene key — a storey index or 'car' — start, stop)."""
    keys = ["car" if r else int(k) for k, r in zip(route.storey, route.riding)]
    runs, start = [], 0
    for i in range(1, len(keys) + 1):
        if i == len(keys) or keys[i] != keys[start]:
            runs.append((keys[start], start, i))
            start = i
    return runs


def render_storey_route(building, route: StoreyRoute, condition: Condition, backend: str = "pyrender",
                        progress: bool = False, chunk: int = 16, seed: int = 0) -> tuple[list[np.ndarray], dict]:
    """The camera's images of every keyframe of a building route, and the camera's description."""
    from tqdm import tqdm

    from topobench_sim.render.camera import CameraPipeline

    require("sim", "rendering")
    cam = camera_model(building.recipe.camera)
    k = cam.intrinsics
    sensor = CameraPipeline(cam.effects, cam.lens, k.width, k.height, seed)
    xy, yaw, t = route.route.xy, route.route.yaw, route.t
    renderers: dict = {}

    def renderer(key):
        if key not in renderers:
            world = building.car if key == "car" else building.storeys[key]
            renderers[key] = get_renderer(backend, world, condition, cam, _kept_clear(route, key))
        return renderers[key]

    images: list[np.ndarray] = []
    bar = tqdm(total=len(route), desc="render", unit="frame", disable=None if progress else True, leave=False)
    for key, start, stop in scene_runs(route):
        poses = camera_poses(route.route, cam.height_m)[start:stop]
        for a in range(0, len(poses), chunk):
            for i, img in enumerate(renderer(key).render(poses[a:a + chunk]), start + a):
                step = (0.0, 0.0, 0.0) if i == 0 else relative_step(xy[i - 1], yaw[i - 1], xy[i], yaw[i])
                dt = 0.0 if i == 0 else float(t[i] - t[i - 1])
                images.append(sensor.process(img, i, step, dt))
            bar.update(min(chunk, len(poses) - a))
    bar.close()
    return images, camera_description(sensor, route.route)


def _kept_clear(route: StoreyRoute, key) -> np.ndarray:
    """What a scene's condition keeps clear: the keyframes that render in it, or, for a storey of a
    driven tour, its stretch of the driven line."""
    r = route.route
    if key != "car" and r.trace is not None and route.trace_storey is not None:
        return r.trace[route.trace_storey == key]
    return r.xy[[i for i in range(len(route)) if ("car" if route.riding[i] else int(route.storey[i])) == key]]


def storey_frames(building, route: StoreyRoute) -> tuple[Frame, ...]:
    """frames.csv rows of a building route: z is the floor's height plus the camera's (a driven tour's
    own camera height, where it has one), t the route's time."""
    h = building.recipe.camera.height_m if route.route.height is None else route.route.height
    r = route.route
    return tuple(Frame(index=i, t=round(float(route.t[i]), 6), image=f"images/{i:06d}.png",
                       x=round(float(r.xy[i, 0]), 6), y=round(float(r.xy[i, 1]), 6),
                       z=round(float(route.floor_z[i]) + h, 6), yaw=round(float(r.yaw[i]), 6), s=round(float(r.s[i]), 6))
                 for i in range(len(route)))


def write_storey_traversal(building, route: StoreyRoute, condition: Condition, out: Path, *, name: str | None = None,
                           backend: str = "pyrender", seed: int = 0, force: bool = False, progress: bool = False) -> Path:
    """Render a building route and write it as a traversal folder (as write_rendered_traversal)."""
    images, camera = render_storey_route(building, route, condition, backend, progress, seed=seed)
    worlds = list(building.storeys) + ([building.car] if building.car is not None else [])
    return write_frames(Path(out), worlds, storey_frames(building, route), images, camera, condition, backend, name,
                        force)
