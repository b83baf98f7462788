"""The Renderer protocol and the camera model shared by every backend."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from topobench_sim.records import Intrinsics
from topobench_sim.render.camera import CameraEffects
from topobench_sim.render.lens import Lens
from topobench_sim.world.recipe import CameraSpec


@dataclass(frozen=True)
class CameraModel:
    """The robot's camera: its output image's intrinsics (the lens's focal length in pixels at the
    centre, square pixels, centred principal point), mounting height, lens and sensor effects."""

    intrinsics: Intrinsics
    height_m: float
    lens: Lens = Lens("pinhole", 75.0)
    effects: CameraEffects = CameraEffects.off()


def camera_model(spec: CameraSpec) -> CameraModel:
    """The camera model of a recipe's camera: intrinsics from image size and lens."""
    from topobench_sim.render.lens import centre_focal_px

    if spec.lens.kind == "pinhole":
        fx = (spec.width / 2) / math.tan(math.radians(spec.lens.fov_deg) / 2)
    else:
        fx = centre_focal_px(spec.lens, spec.width, spec.height)
    return CameraModel(Intrinsics(spec.width, spec.height, fx, fx, spec.width / 2, spec.height / 2), spec.height_m,
                       spec.lens, spec.effects)


class Renderer(Protocol):
    """Renders views of one world under one condition."""

    name: str

    def render(self, poses: np.ndarray) -> list[np.ndarray]:
        """RGB uint8 images for (n, 4) poses (x, y, z, yaw) in the world's z-up frame, or (n, 5) poses
        whose fifth column is the camera's pitch (rad, positive up; a test platform's camera)."""
        ...


def camera_poses(route, height_m: float) -> np.ndarray:
    """The renderer's poses of a route's keyframes (a routes/plan.py Route): (n, 4) x, y, z, yaw at the
    route's camera height (the scene camera's where the route has none), and a fifth column, pitch,
    where the route's camera is pitched."""
    z = height_m if route.height is None else route.height
    poses = np.column_stack([route.xy, np.full(len(route.xy), z), route.yaw])
    return poses if not route.pitch else np.column_stack([poses, np.full(len(poses), route.pitch)])


def camera_description(sensor, route) -> dict:
    """meta.json's camera of a rendered route: the sensor's description (render/camera.py), and the
    pitch of a route's camera where it is pitched (the test platform's camera looks up or down)."""
    camera = sensor.describe()
    if route.pitch:
        camera["pitch_deg"] = round(math.degrees(route.pitch), 6)
    return camera
