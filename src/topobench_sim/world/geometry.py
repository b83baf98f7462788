"""World geometry as textured boxes, merged into one triangle batch per material for speed."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

import topobench_sim.exact as exact


@dataclass(frozen=True)
class Box:
    """A box rotated by `yaw` about z; its texture repeats every `tile` metres on every face."""

    center: tuple[float, float, float]
    size: tuple[float, float, float]
    material: str
    yaw: float = 0.0
    tile: float = 1.0

    def moved(self, dx: float, dy: float, dyaw: float = 0.0, pivot: tuple[float, float] | None = None) -> "Box":
        """The same box translated (and rotated about `pivot`, default its own centre)."""
        cx, cy, cz = self.center
        if dyaw and pivot is not None:
            c, s = math.cos(dyaw), math.sin(dyaw)
            px, py = pivot
            cx, cy = px + c * (cx - px) - s * (cy - py), py + s * (cx - px) + c * (cy - py)
        return Box((cx + dx, cy + dy, cz), self.size, self.material, self.yaw + dyaw, self.tile)

    def footprint(self) -> np.ndarray:
        """The 4 floor-plan corners (x, y) of the box."""
        hx, hy = self.size[0] / 2, self.size[1] / 2
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        local = np.array([[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]])
        return exact.matmul(local, np.array([[c, s], [-s, c]])) + np.array(self.center[:2])


# Per face: outward normal and the two in-plane axes (u, v) in box coordinates.
_FACES = [((1, 0, 0), (0, 1, 0), (0, 0, 1)), ((-1, 0, 0), (0, -1, 0), (0, 0, 1)),
          ((0, 1, 0), (-1, 0, 0), (0, 0, 1)), ((0, -1, 0), (1, 0, 0), (0, 0, 1)),
          ((0, 0, 1), (1, 0, 0), (0, 1, 0)), ((0, 0, -1), (1, 0, 0), (0, -1, 0))]


@dataclass
class MeshBatch:
    """Triangles of one material: positions (n, 3), normals (n, 3), uvs (n, 2), faces (m, 3)."""

    positions: np.ndarray
    normals: np.ndarray
    uvs: np.ndarray
    faces: np.ndarray


def boxes_to_batch(boxes: list[Box]) -> MeshBatch:
    """One vertex buffer for many boxes (4 vertices per face, so every face has its own normal and UVs)."""
    n = len(boxes)
    centers = np.array([b.center for b in boxes], float)
    half = np.array([b.size for b in boxes], float) / 2
    yaw = np.array([b.yaw for b in boxes], float)
    tile = np.array([b.tile for b in boxes], float)
    c, s = np.cos(yaw), np.sin(yaw)
    rot = np.zeros((n, 3, 3))
    rot[:, 0, 0], rot[:, 0, 1], rot[:, 1, 0], rot[:, 1, 1], rot[:, 2, 2] = c, -s, s, c, 1
    pos, nor, uv = [], [], []
    corners = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]], float)
    for normal, u_ax, v_ax in _FACES:
        nrm, u, v = np.array(normal, float), np.array(u_ax, float), np.array(v_ax, float)
        # Local corner positions for each box: centre of face ± half extents along u and v.
        face_c = nrm[None, :] * half
        hu = (np.abs(u)[None, :] * half).sum(axis=1)
        hv = (np.abs(v)[None, :] * half).sum(axis=1)
        local = (face_c[:, None, :] + corners[None, :, 0:1] * hu[:, None, None] * u[None, None, :]
                 + corners[None, :, 1:2] * hv[:, None, None] * v[None, None, :])
        pos.append(np.einsum("nij,nkj->nki", rot, local) + centers[:, None, :])
        nor.append(np.broadcast_to(np.einsum("nij,j->ni", rot, nrm)[:, None, :], (n, 4, 3)))
        face_uv = np.stack([corners[:, 0][None, :] * hu[:, None], corners[:, 1][None, :] * hv[:, None]], axis=-1)
        uv.append(face_uv / tile[:, None, None] + 0.5)
    positions = np.stack(pos, axis=1).reshape(-1, 3)
    normals = np.stack(nor, axis=1).reshape(-1, 3)
    uvs = np.stack(uv, axis=1).reshape(-1, 2)
    quad = np.array([[0, 1, 2], [0, 2, 3]])
    faces = (np.arange(n * 6)[:, None, None] * 4 + quad[None]).reshape(-1, 3)
    return MeshBatch(positions.astype(np.float32), normals.astype(np.float32), uvs.astype(np.float32), faces.astype(np.int64))


def merge_by_material(boxes: list[Box]) -> dict[str, MeshBatch]:
    """Geometry merged per material, materials in sorted order (same boxes, same buffers)."""
    return {m: boxes_to_batch(group) for m, group in group_by_material(boxes).items()}


def group_by_material(boxes: list[Box]) -> dict[str, list[Box]]:
    """Boxes per material, materials in sorted order, boxes in their given order."""
    groups: dict[str, list[Box]] = {}
    for b in boxes:
        groups.setdefault(b.material, []).append(b)
    return {m: groups[m] for m in sorted(groups)}
