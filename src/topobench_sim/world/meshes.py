"""A world's geometry as triangle batches per material, in world coordinates: boxes (optionally
subdivided, so that light baked per vertex can vary across a wall) and catalog models placed as
pieces. What rendering, baking and export draw from."""

from __future__ import annotations

import math

import numpy as np

import topobench_sim.exact as exact
from topobench_sim.world.geometry import _FACES, Box, MeshBatch, boxes_to_batch, group_by_material


def _face_grid(b: Box, normal, u_ax, v_ax, max_edge: float) -> MeshBatch:
    """One face of a box as a grid of quads no longer than `max_edge`, UVs as boxes_to_batch makes them."""
    half = np.array(b.size, float) / 2
    nrm, u, v = (np.array(a, float) for a in (normal, u_ax, v_ax))
    hu, hv = float(exact.matmul(np.abs(u), half)), float(exact.matmul(np.abs(v), half))
    nu, nv = max(1, math.ceil(2 * hu / max_edge)), max(1, math.ceil(2 * hv / max_edge))
    su, sv = np.linspace(-1.0, 1.0, nu + 1), np.linspace(-1.0, 1.0, nv + 1)
    gu, gv = np.meshgrid(su, sv, indexing="ij")
    local = nrm * half + gu[..., None] * hu * u + gv[..., None] * hv * v
    c, s = math.cos(b.yaw), math.sin(b.yaw)
    rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    pos = exact.matmul(local.reshape(-1, 3), rot.T) + np.array(b.center)
    uv = np.stack([gu.ravel() * hu, gv.ravel() * hv], axis=1) / b.tile + 0.5
    idx = np.arange((nu + 1) * (nv + 1)).reshape(nu + 1, nv + 1)
    a, bb, cc, d = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()
    faces = np.concatenate([np.stack([a, bb, cc], 1), np.stack([a, cc, d], 1)])
    nor = np.broadcast_to(exact.matmul(rot, nrm), pos.shape)
    return MeshBatch(pos.astype(np.float32), np.ascontiguousarray(nor, np.float32), uv.astype(np.float32),
                     faces.astype(np.int64))


def concat(batches: list[MeshBatch]) -> MeshBatch:
    """Several batches as one (face indices shifted), in order."""
    if len(batches) == 1:
        return batches[0]
    offsets = np.cumsum([0] + [len(b.positions) for b in batches[:-1]])
    return MeshBatch(np.concatenate([b.positions for b in batches]), np.concatenate([b.normals for b in batches]),
                     np.concatenate([b.uvs for b in batches]),
                     np.concatenate([b.faces + o for b, o in zip(batches, offsets)]))


def box_batches(boxes: list[Box], max_edge: float | None = None) -> dict[str, MeshBatch]:
    """Boxes per material (sorted); with `max_edge`, faces longer than it are split into a grid."""
    out = {}
    for m, group in group_by_material(boxes).items():
        if max_edge is None:
            out[m] = boxes_to_batch(group)
            continue
        small = [b for b in group if max(b.size) <= max_edge]
        parts = [boxes_to_batch(small)] if small else []
        for b in group:
            if max(b.size) > max_edge:
                parts += [_face_grid(b, *f, max_edge) for f in _FACES]
        out[m] = concat(parts)
    return out


def piece_batches(assets, pieces) -> dict[str, MeshBatch]:
    """Catalog models placed in the world, per world material (a part's own, or the piece's override)."""
    from topobench_sim.world.catalog import model_mesh_of, piece_materials

    groups: dict[str, list[MeshBatch]] = {}
    for p in pieces:
        mesh = model_mesh_of(assets, p.model)
        m = p.matrix(mesh.size)
        normal_m = exact.inv3(m[:3, :3]).T
        for name, part in piece_materials(assets, p):
            pos = exact.matmul(part.positions.astype(np.float64), m[:3, :3].T) + m[:3, 3]
            nor = exact.matmul(part.normals.astype(np.float64), normal_m.T)
            nor /= np.maximum(np.linalg.norm(nor, axis=1, keepdims=True), 1e-12)
            faces = part.faces.astype(np.int64)
            if exact.det3(m[:3, :3]) < 0:
                faces = faces[:, ::-1]
            groups.setdefault(name, []).append(MeshBatch(pos.astype(np.float32), nor.astype(np.float32), part.uvs, faces))
    return {name: concat(groups[name]) for name in sorted(groups)}


def merge(*dicts: dict[str, MeshBatch]) -> dict[str, MeshBatch]:
    """Batches of several sources merged per material, materials sorted."""
    out: dict[str, list[MeshBatch]] = {}
    for d in dicts:
        for name, b in d.items():
            out.setdefault(name, []).append(b)
    return {name: concat(out[name]) for name in sorted(out)}
