"""Wavefront OBJ and MTL, as Sweet Home 3D libraries ship them, read from inside a library.

One part per material: triangles (polygons fanned), each vertex a distinct (position, uv, normal)
triple of the file; missing normals are made from the faces, smoothed within a smoothing group
(`s N`) and flat outside one (`s off`). Materials named without an MTL file ("white", "flbrown")
come from the application's default table (library.default_materials_mtl)."""

from __future__ import annotations

import posixpath
from dataclasses import dataclass
from typing import Callable

import numpy as np

import topobench_sim.exact as exact


@dataclass(frozen=True)
class ObjMaterial:
    """What an MTL entry says about a surface: diffuse colour (linear 0–1), opacity, an optional
    diffuse texture (its path inside the library)."""

    name: str
    colour: tuple[float, float, float] = (0.8, 0.8, 0.8)
    opacity: float = 1.0
    texture: str | None = None


@dataclass
class MeshPart:
    """The triangles of one material: positions (n, 3), normals (n, 3), uvs (n, 2), faces (m, 3)."""

    material: ObjMaterial
    positions: np.ndarray
    normals: np.ndarray
    uvs: np.ndarray
    faces: np.ndarray


def parse_mtl(text: str, folder: str = "") -> dict[str, ObjMaterial]:
    """Materials of an MTL text; texture paths are resolved against `folder` (the MTL's folder)."""
    out: dict[str, ObjMaterial] = {}
    name, fields = None, {}

    def close():
        if name is not None:
            out[name] = ObjMaterial(name, **fields)

    for raw in text.splitlines():
        parts = raw.strip().split(None, 1)
        if not parts or parts[0].startswith("#"):
            continue
        key, rest = parts[0], parts[1].strip() if len(parts) > 1 else ""
        if key == "newmtl":
            close()
            name, fields = rest, {}
        elif name is None:
            continue
        elif key == "Kd":
            vals = [float(v) for v in rest.split()[:3]]
            fields["colour"] = tuple(vals + vals[-1:] * (3 - len(vals)))[:3]
        elif key == "d":
            fields["opacity"] = float(rest.split()[-1])
        elif key == "Tr":
            fields["opacity"] = 1.0 - float(rest.split()[-1])
        elif key == "map_Kd" and rest:
            fields["texture"] = posixpath.normpath(posixpath.join(folder, _map_file(rest)))
    close()
    return out


def _map_file(rest: str) -> str:
    """The file name of a `map_Kd [options] file` line (options are `-x value…`)."""
    tokens = rest.split()
    i = 0
    while i < len(tokens) and tokens[i].startswith("-") and len(tokens[i]) > 1:
        i += 2 if tokens[i] not in ("-s", "-o", "-t") else 4
    return " ".join(tokens[i:]) if i < len(tokens) else tokens[-1]


@dataclass
class _Corners:
    v: list[int]
    t: list[int]
    n: list[int]
    smooth: list[int]
    material: list[int]


def _resolve(idx: str, count: int) -> int:
    i = int(idx)
    return i - 1 if i > 0 else count + i


def _convex_fan(pts: np.ndarray) -> bool:
    """Whether a planar polygon is convex (a fan then triangulates it)."""
    n = np.cross(pts[1] - pts[0], pts[2] - pts[0])
    for k in range(3, len(pts)):
        n = n + np.cross(pts[k - 1] - pts[0], pts[k] - pts[0])
    e = np.roll(pts, -1, axis=0) - pts
    turns = exact.matmul(np.cross(e, np.roll(e, -1, axis=0)), n)
    return bool((turns >= -1e-12).all())


def ear_clip(pts: np.ndarray) -> list[tuple[int, int, int]]:
    """Triangles (indices into `pts`) of a simple planar polygon, convex or not (ear clipping in the
    polygon's dominant plane): a door frame's U-shaped face is one such polygon."""
    n = np.zeros(3)
    for k in range(len(pts)):
        n += np.cross(pts[k], pts[(k + 1) % len(pts)])
    drop = int(np.argmax(np.abs(n)))
    p2 = np.delete(pts, drop, axis=1)
    if n[drop] < 0:
        p2 = p2[:, ::-1]  # counter-clockwise in the projection
    idx = list(range(len(pts)))
    out = []

    def cross(a, b, c):
        return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])

    guard = 0
    while len(idx) > 3 and guard < 10 * len(pts):
        guard += 1
        for j in range(len(idx)):
            a, b, c = idx[j - 1], idx[j], idx[(j + 1) % len(idx)]
            if cross(p2[a], p2[b], p2[c]) <= 1e-12:
                continue  # reflex corner: not an ear
            if any(cross(p2[a], p2[b], p2[q]) >= 0 and cross(p2[b], p2[c], p2[q]) >= 0 and cross(p2[c], p2[a], p2[q]) >= 0
                   for q in idx if q not in (a, b, c)):
                continue
            out.append((a, b, c))
            idx.pop(j)
            break
        else:
            break  # degenerate polygon: fan what is left
    out += [(idx[0], idx[k], idx[k + 1]) for k in range(1, len(idx) - 1)]
    return out


PANE = "sweethome3d_window_pane"  # Sweet Home 3D draws groups of this name as window glass


def _material_index(materials: list[str], name: str) -> int:
    if name not in materials:
        materials.append(name)
    return materials.index(name)


def _parse_obj_lines(text: str):  # long: one pass over every statement of the file
    """Vertex arrays and per-triangle-corner indices (position, uv, normal; −1 where absent)."""
    v, vt, vn = [], [], []
    c = _Corners([], [], [], [], [])
    materials: list[str] = []
    libs: list[str] = []
    current, smooth, pane = -1, 0, False
    chosen = -1  # the material named by the last usemtl (a window pane group overrides it)
    for raw in text.splitlines():
        if not raw or raw[0] == "#":
            continue
        parts = raw.split()
        if not parts:
            continue
        key = parts[0]
        if key == "v":
            v.append((float(parts[1]), float(parts[2]), float(parts[3])))
        elif key == "vt":
            vt.append((float(parts[1]), float(parts[2]) if len(parts) > 2 else 0.0))
        elif key == "vn":
            vn.append((float(parts[1]), float(parts[2]), float(parts[3])))
        elif key == "f":
            corners = []
            for tok in parts[1:]:
                bits = tok.split("/")
                corners.append((_resolve(bits[0], len(v)),
                                _resolve(bits[1], len(vt)) if len(bits) > 1 and bits[1] else -1,
                                _resolve(bits[2], len(vn)) if len(bits) > 2 and bits[2] else -1))
            tris = [(0, k, k + 1) for k in range(1, len(corners) - 1)]
            if len(corners) > 4 or (len(corners) == 4 and not _convex_fan(np.array([v[c[0]] for c in corners], float))):
                tris = ear_clip(np.array([v[c[0]] for c in corners], float))
            for tri in tris:
                for a in (corners[tri[0]], corners[tri[1]], corners[tri[2]]):
                    c.v.append(a[0])
                    c.t.append(a[1])
                    c.n.append(a[2])
                    c.smooth.append(smooth)
                    c.material.append(current)
        elif key == "usemtl":
            name = raw.split(None, 1)[1].strip() if len(parts) > 1 else ""
            if name not in materials:
                materials.append(name)
            chosen = materials.index(name)
            current = _material_index(materials, PANE) if pane else chosen
        elif key in ("g", "o"):
            pane = len(parts) > 1 and parts[1].startswith(PANE)
            current = _material_index(materials, PANE) if pane else chosen
        elif key == "mtllib":
            libs.append(raw.split(None, 1)[1].strip())
        elif key == "s":
            smooth = 0 if len(parts) < 2 or parts[1] in ("off", "0") else (int(parts[1]) if parts[1].isdigit() else 1)
    return (np.array(v, float).reshape(-1, 3), np.array(vt, float).reshape(-1, 2), np.array(vn, float).reshape(-1, 3),
            c, materials, libs)


def _fill_normals(pos: np.ndarray, vn: np.ndarray, c: _Corners) -> tuple[np.ndarray, np.ndarray]:
    """Every corner's normal index into a normal table that now also holds made-up normals."""
    vi, ni, smooth = np.array(c.v), np.array(c.n), np.array(c.smooth)
    tri = vi.reshape(-1, 3)
    face_n = np.cross(pos[tri[:, 1]] - pos[tri[:, 0]], pos[tri[:, 2]] - pos[tri[:, 0]])  # area-weighted
    missing = ni < 0
    if not missing.any():
        return vn, ni
    corner_face = np.arange(len(vi)) // 3
    keys = np.where(smooth > 0, vi * 1024 + smooth % 1024, -1 - corner_face)  # flat: one key per face
    sel = np.flatnonzero(missing)
    uniq, inv = np.unique(keys[sel], return_inverse=True)
    acc = np.zeros((len(uniq), 3))
    np.add.at(acc, inv, face_n[corner_face[sel]])
    length = np.linalg.norm(acc, axis=1, keepdims=True)
    acc = np.where(length > 1e-20, acc / np.maximum(length, 1e-20), np.array([0.0, 0.0, 1.0]))
    ni = ni.copy()
    ni[sel] = len(vn) + inv
    return np.concatenate([vn, acc]), ni


def read_obj(data: bytes, materials_of: Callable[[list[str]], dict[str, ObjMaterial]]) -> list[MeshPart]:
    """The parts of an OBJ file; `materials_of(mtllib names)` gives the materials they (and the
    default table) define. Materials the file names but nobody defines are a neutral grey."""
    pos, vt, vn, c, names, libs = _parse_obj_lines(data.decode("utf-8", "replace"))
    if not c.v:
        return []
    materials = materials_of(libs)
    vn, ni = _fill_normals(pos, vn, c)
    vi, ti, mi = np.array(c.v), np.array(c.t), np.array(c.material)
    lengths = np.linalg.norm(vn, axis=1, keepdims=True)
    vn = np.where(lengths > 1e-20, vn / np.maximum(lengths, 1e-20), np.array([0.0, 0.0, 1.0]))
    uv_table = np.concatenate([vt, np.zeros((1, 2))])  # row −1: no uv
    parts = []
    for m in np.unique(mi):
        sel = mi == m
        triple = np.stack([vi[sel], ti[sel], ni[sel]], axis=1)
        uniq, inv = np.unique(triple, axis=0, return_inverse=True)
        name = names[m] if m >= 0 else ""
        mat = materials.get(name) or ObjMaterial(name or "default", opacity=0.2 if name == PANE else 1.0)
        parts.append(MeshPart(mat, pos[uniq[:, 0]].astype(np.float32), vn[uniq[:, 2]].astype(np.float32),
                              uv_table[uniq[:, 1]].astype(np.float32), inv.reshape(-1).reshape(-1, 3).astype(np.int32)))
    return parts
