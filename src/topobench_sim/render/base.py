"""The Renderer protocol and the camera model shared by every backend."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from topobench_sim.records import Intrinsics
from topobench_sim.world.recipe import CameraSpec


@dataclass(frozen=True)
class CameraModel:
    """Pinhole intrinsics and mounting height of the robot's camera."""

    intrinsics: Intrinsics
    height_m: float


def camera_model(spec: CameraSpec) -> CameraModel:
    """Intrinsics from image size and horizontal field of view (square pixels, centred principal point)."""
    fx = (spec.width / 2) / math.tan(math.radians(spec.fov_deg) / 2)
    return CameraModel(Intrinsics(spec.width, spec.height, fx, fx, spec.width / 2, spec.height / 2), spec.height_m)


class Renderer(Protocol):
    """Renders views of one world under one condition."""

    name: str

    def render(self, poses: np.ndarray) -> list[np.ndarray]:
        """RGB uint8 images for (n, 4) poses (x, y, z, yaw) in the world's z-up frame."""
        ...
