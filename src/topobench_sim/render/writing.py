"""Rendered frames written as a traversal folder: images, frames.csv, meta.json with the credits of
the worlds they show (one world, or a building's storeys and its lift car)."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from topobench_sim.io.atomic import staged_dir
from topobench_sim.io.traversal import write_traversal
from topobench_sim.records import Frame, Traversal, TraversalMeta
from topobench_sim.render.base import camera_model
from topobench_sim.version import __version__
from topobench_sim.world.conditions import Condition
from topobench_sim.world.record import World


def write_frames(out: Path, worlds: list[World], frames: tuple[Frame, ...], images: list[np.ndarray], camera: dict,
                 condition: Condition, backend: str, name: str | None, force: bool) -> Path:
    """Write rendered frames of the given worlds (one, or a building's storeys) as a traversal folder,
    atomically: images/, frames.csv, meta.json with the worlds' credits."""
    from topobench_sim.world.attribution import credits_json, world_credits

    world = worlds[0]
    cam = camera_model(world.recipe.camera)
    credits = sorted({c for w in worlds for c in world_credits(w)}, key=lambda c: (c.library, c.kind, c.id))
    credits = tuple(credits_json(credits))
    licence = "CC0-1.0" if not credits else \
        "CC-BY-3.0: renders of Sweet Home 3D models and textures (see attribution)"
    meta = TraversalMeta(env=world.recipe.name, condition=condition.name, intrinsics=cam.intrinsics,
                         source=f"topobench-sim {__version__} ({backend}), recipe {world.recipe.name} seed {world.recipe.seed}",
                         licence=licence, camera=camera, attribution=credits)
    with staged_dir(out, force) as tmp:
        (tmp / "images").mkdir()
        for fr, img in zip(frames, images):
            ok, png = cv2.imencode(".png", img[:, :, ::-1], [cv2.IMWRITE_PNG_COMPRESSION, 3])
            (tmp / fr.image).write_bytes(png.tobytes())
        write_traversal(Traversal(name or out.name, meta, frames), tmp)
    return out
