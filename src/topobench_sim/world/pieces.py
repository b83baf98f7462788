"""A catalog model placed in a world: which model, where, turned how, at what size, with which of
its materials replaced (a coloured door leaf, a picture in a frame).

The item frame is the one furniture uses (world/furniture.py): x across the item, centred; y its
depth from the back (0) to the front; z up from the item's bottom. A piece at (x, y, z) with yaw
puts the back-centre-bottom there, its front facing the direction yaw + 90° (so yaw 0 faces +y)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

import topobench_sim.exact as exact


@dataclass(frozen=True)
class Piece:
    """One placed model. `size` (w, d, h) in metres; `materials` replaces model materials by world
    materials ((model material name, world material name) pairs)."""

    model: str
    x: float
    y: float
    z: float
    yaw: float
    size: tuple[float, float, float]
    materials: tuple[tuple[str, str], ...] = ()

    def moved(self, dx: float, dy: float, dyaw: float = 0.0, pivot: tuple[float, float] | None = None) -> "Piece":
        """The same piece translated (and rotated about `pivot`, default its own origin)."""
        x, y = self.x, self.y
        if dyaw and pivot is not None:
            c, s = math.cos(dyaw), math.sin(dyaw)
            px, py = pivot
            x, y = px + c * (x - px) - s * (y - py), py + s * (x - px) + c * (y - py)
        return Piece(self.model, x + dx, y + dy, self.z, self.yaw + dyaw, self.size, self.materials)

    def footprint(self) -> np.ndarray:
        """The 4 floor-plan corners (x, y) of the piece's box."""
        w, d, _ = self.size
        local = np.array([[-w / 2, 0.0], [w / 2, 0.0], [w / 2, d], [-w / 2, d]])
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return exact.matmul(local, np.array([[c, s], [-s, c]])) + np.array([self.x, self.y])

    def matrix(self, model_size: tuple[float, float, float]) -> np.ndarray:
        """4×4 transform from the model mesh's item frame (at its catalog size) to the world."""
        scale = np.array(self.size, float) / np.maximum(np.array(model_size, float), 1e-9)
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        m = np.eye(4)
        m[:3, :3] = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]) * scale  # times diag(scale): each column scaled
        m[:3, 3] = (self.x, self.y, self.z)
        return m

    @property
    def bottom(self) -> float:  # noqa: D102
        return self.z

    @property
    def top(self) -> float:  # noqa: D102
        return self.z + self.size[2]
