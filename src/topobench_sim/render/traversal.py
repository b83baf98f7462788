"""Render a route through a world under a condition and write it as a Traversal folder."""

from __future__ import annotations

import csv
import io
from pathlib import Path

import cv2
import numpy as np

from topobench_sim import __version__
from topobench_sim.io.atomic import staged_dir
from topobench_sim.io.traversal import write_traversal
from topobench_sim.records import Frame, Traversal, TraversalMeta
from topobench_sim.render.base import camera_model, get_renderer
from topobench_sim.routes.plan import OdometryNoise, Route, noisy_odometry
from topobench_sim.world.build import World
from topobench_sim.world.conditions import Condition

SPEED = 0.6  # m/s: timestamps are travelled distance over a walking robot's speed
ODOMETRY_HEADER = ("index", "dx", "dy", "dyaw")


def odometry_csv_text(steps: np.ndarray) -> str:
    """odometry.csv: per keyframe the noisy motion (robot frame) since the previous keyframe."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(ODOMETRY_HEADER)
    for i, (dx, dy, dyaw) in enumerate(steps):
        w.writerow([i, repr(float(dx)), repr(float(dy)), repr(float(dyaw))])
    return buf.getvalue()


def render_route(world: World, route: Route, condition: Condition, backend: str = "pyrender",
                 progress: bool = False, chunk: int = 16) -> list[np.ndarray]:
    """RGB images of every keyframe of a route."""
    from tqdm import tqdm

    cam = camera_model(world.recipe.camera)
    renderer = get_renderer(backend, world, condition, cam)
    poses = np.column_stack([route.xy, np.full(len(route.xy), cam.height_m), route.yaw])
    images: list[np.ndarray] = []
    bar = tqdm(total=len(poses), desc="render", unit="frame", disable=None if progress else True, leave=False)
    for start in range(0, len(poses), chunk):
        images += renderer.render(poses[start:start + chunk])
        bar.update(min(chunk, len(poses) - start))
    bar.close()
    return images


def write_rendered_traversal(world: World, route: Route, condition: Condition, out: Path, *, name: str | None = None,
                             backend: str = "pyrender", noise: OdometryNoise = OdometryNoise(), seed: int = 0,
                             force: bool = False, progress: bool = False) -> Path:
    """Render and write `out/` = frames.csv, images/, meta.json, odometry.csv; returns `out`."""
    out = Path(out)
    images = render_route(world, route, condition, backend, progress)
    cam = camera_model(world.recipe.camera)
    frames = tuple(Frame(index=i, t=round(float(route.s[i]) / SPEED, 6), image=f"images/{i:06d}.png",
                         x=round(float(route.xy[i, 0]), 6), y=round(float(route.xy[i, 1]), 6), z=cam.height_m,
                         yaw=round(float(route.yaw[i]), 6), s=round(float(route.s[i]), 6)) for i in range(len(images)))
    meta = TraversalMeta(env=world.recipe.name, condition=condition.name, intrinsics=cam.intrinsics,
                         source=f"topobench-sim {__version__} ({backend}), recipe {world.recipe.name} seed {world.recipe.seed}",
                         licence="CC0-1.0")
    with staged_dir(out, force) as tmp:
        (tmp / "images").mkdir()
        for fr, img in zip(frames, images):
            ok, png = cv2.imencode(".png", img[:, :, ::-1], [cv2.IMWRITE_PNG_COMPRESSION, 3])
            (tmp / fr.image).write_bytes(png.tobytes())
        write_traversal(Traversal(name or out.name, meta, frames), tmp)
        (tmp / "odometry.csv").write_text(odometry_csv_text(noisy_odometry(route.xy, route.yaw, noise, seed)),
                                          encoding="utf-8")
    return out
