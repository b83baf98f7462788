"""A catalog model as the world places it: its OBJ read from the library, turned by the catalog's
`modelRotation`, stretched to the catalog's width × depth × height as Sweet Home 3D does, and put in
the world's item frame (x across the item, centred; y its depth from the back at 0 to the front;
z up from the floor of the item at 0). Heavy models are simplified to a face budget. Results are
cached per library digest and model id, so a world builds from the cache after the first time."""

from __future__ import annotations

import hashlib
import json
import re
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

import topobench_sim.exact as exact
from topobench_sim.assets.library import CatalogModel, Library
from topobench_sim.assets.obj import MeshPart, ObjMaterial, parse_mtl, read_obj
from topobench_sim.io.atomic import write_bytes_atomic

MESH_VERSION = 8  # bump when the processing below changes what a cached mesh holds
MAX_FACES = 1200  # the most faces a model keeps (quadric decimation above its budget, face_budget)
MIN_AREA_KEPT = 0.85  # a decimation that loses more of a part's surface than this (thin shelves, legs) is undone
MIN_OPACITY = 0.75  # parts more transparent than this (window glass) are left out
# Sweet Home 3D models: x right, y up, front towards +z. The item frame: x across, y depth (front
# towards +y), z up. (X, Y, Z) → (−X, Z, Y) is the proper rotation between the two.
TO_ITEM = np.array([[-1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]])


@dataclass
class ModelMesh:
    """A model in the item frame, stretched to its catalog size: its parts (one per material)."""

    key: str
    parts: list[MeshPart]
    size: tuple[float, float, float]

    @property
    def faces(self) -> int:  # noqa: D102
        return sum(len(p.faces) for p in self.parts)


def _materials_of(library: Library, folder: str, default_mtl: str):
    def load(names: list[str]) -> dict[str, ObjMaterial]:
        out = parse_mtl(default_mtl) if default_mtl else {}
        for name in names:
            member = f"{folder}/{name}" if folder else name
            if library.exists(member):
                out.update(parse_mtl(library.read(member).decode("utf-8", "replace"), folder))
        return out
    return load


def _stretch(parts: list[MeshPart], model: CatalogModel) -> list[MeshPart]:
    """Rotate, scale the box to the catalog size and move into the item frame (in place of copies)."""
    rot = np.array(model.rotation, float).reshape(3, 3)
    allpos = exact.matmul(np.concatenate([p.positions for p in parts]).astype(float), rot.T)
    lo, hi = allpos.min(axis=0), allpos.max(axis=0)
    span = np.where(hi - lo > 1e-9, hi - lo, 1.0)
    scale = np.array([model.width, model.height, model.depth]) / span  # SH3D: x width, y height, z depth
    out = []
    for p in parts:
        pos = (exact.matmul(p.positions.astype(float), rot.T) - lo) * scale
        pos[:, 0] -= model.width / 2
        nor = exact.matmul(p.normals.astype(float), rot.T) / scale
        nor /= np.maximum(np.linalg.norm(nor, axis=1, keepdims=True), 1e-12)
        item_pos, item_nor = exact.matmul(pos, TO_ITEM.T), exact.matmul(nor, TO_ITEM.T)
        out.append(MeshPart(p.material, item_pos.astype(np.float32), item_nor.astype(np.float32), p.uvs, p.faces))
    return out


def _simplify(part: MeshPart, target: int) -> MeshPart:
    """A part with about `target` faces: its vertices welded by position (so uv seams do not stop
    the decimation), quadric decimation, then every new vertex takes the uv and normal of the
    nearest original vertex."""
    import fast_simplification
    from scipy.spatial import cKDTree

    uniq, inv = np.unique(np.round(part.positions.astype(np.float64), 5), axis=0, return_inverse=True)
    faces = inv.reshape(-1)[part.faces]
    faces = faces[(faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2]) & (faces[:, 0] != faces[:, 2])]
    if len(faces) <= target:
        return part
    pos, new_faces = fast_simplification.simplify(uniq.astype(np.float32), faces.astype(np.int64),
                                                  target_count=max(target, 4))
    if len(new_faces) == 0:
        return part
    if len(new_faces) > 2 * target and _loose(new_faces, len(pos)):
        # foliage: leaves are loose quads that do not collapse; keep an even share of them
        keep = np.random.default_rng(len(new_faces)).permutation(len(new_faces))[:target]
        new_faces = new_faces[np.sort(keep)]
    _, nearest = cKDTree(part.positions).query(pos)
    return MeshPart(part.material, pos.astype(np.float32), part.normals[nearest], part.uvs[nearest],
                    new_faces.astype(np.int32))


def _loose(faces: np.ndarray, n: int) -> bool:
    """Whether a mesh is mostly loose little pieces (≤ 40 faces a connected component): leaves."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    a, b = np.concatenate([faces[:, 0], faces[:, 1]]), np.concatenate([faces[:, 1], faces[:, 2]])
    count, _ = connected_components(coo_matrix((np.ones(len(a)), (a, b)), shape=(n, n)), directed=False)
    return len(faces) / max(count, 1) <= 40


def face_budget(model: CatalogModel) -> int:
    """How many faces a model may keep: by its largest side, from 300 (a cup) to MAX_FACES (a
    sofa); at 320×240 a chair keeps its shape with about five hundred."""
    size = max(model.width, model.depth, model.height)
    return int(np.clip(450 * size * size, 300, MAX_FACES))


def _budget(parts: list[MeshPart], max_faces: int) -> list[MeshPart]:
    total = sum(len(p.faces) for p in parts)
    if total <= max_faces:
        return parts
    share = max_faces / total
    return [_kept_shape(p, int(len(p.faces) * share)) if len(p.faces) > 32 else p for p in parts]


def surface_area(part: MeshPart) -> float:
    """A part's total triangle area (m²)."""
    t = part.positions.astype(np.float64)[part.faces]
    return float(0.5 * np.linalg.norm(np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]), axis=1).sum())


def _kept_shape(part: MeshPart, target: int) -> MeshPart:
    """The part simplified to about `target` faces, or up to eight times as many, as long as it
    keeps its surface (MIN_AREA_KEPT); otherwise the part as it is: a budget never costs a model
    its shelves."""
    area = surface_area(part)
    for t in (target, 2 * target, 4 * target, 8 * target):
        out = _simplify(part, t)
        if out is part or area <= 0 or surface_area(out) >= MIN_AREA_KEPT * area:
            return out
    return part


def build_model_mesh(library: Library, model: CatalogModel, default_mtl: str = "", max_faces: int | None = None) -> ModelMesh:
    """Read and normalise a catalog model (no cache); `max_faces` defaults to its face_budget."""
    max_faces = face_budget(model) if max_faces is None else max_faces
    member = model.model.lstrip("/")
    folder = member.rsplit("/", 1)[0] if "/" in member else ""
    parts = read_obj(library.read(member), _materials_of(library, folder, default_mtl))
    parts = [p for p in parts if p.material.opacity >= MIN_OPACITY and len(p.faces)]
    if not parts:
        return ModelMesh(model.key, [], (model.width, model.depth, model.height))
    return ModelMesh(model.key, _budget(_stretch(parts, model), max_faces), (model.width, model.depth, model.height))


def _cache_path(root: Path, library: Library, model: CatalogModel, max_faces: int | None, default_mtl: str = "") -> Path:
    safe = re.sub(r"[^A-Za-z0-9_.-]+", "_", model.id)
    budget = face_budget(model) if max_faces is None else max_faces
    mtl = f"-{hashlib.sha256(default_mtl.encode()).hexdigest()[:8]}" if default_mtl else ""
    return root / "meshes" / f"{library.name}-{library.sha256[:12]}" / f"{safe}-v{MESH_VERSION}-{budget}{mtl}.npz"


def _save(path: Path, mesh: ModelMesh) -> None:
    import io

    arrays = {}
    mats = []
    for i, p in enumerate(mesh.parts):
        arrays.update({f"p{i}": p.positions, f"n{i}": p.normals, f"t{i}": p.uvs, f"f{i}": p.faces})
        mats.append({"name": p.material.name, "colour": list(p.material.colour), "opacity": p.material.opacity,
                     "texture": p.material.texture})
    arrays["meta"] = np.frombuffer(json.dumps({"key": mesh.key, "size": mesh.size, "materials": mats}).encode(), np.uint8)
    buf = io.BytesIO()
    np.savez(buf, **arrays)
    write_bytes_atomic(path, buf.getvalue())


def _load(path: Path) -> ModelMesh:
    with np.load(path) as z:
        meta = json.loads(bytes(z["meta"]).decode())
        parts = [MeshPart(ObjMaterial(m["name"], tuple(m["colour"]), m["opacity"], m["texture"]), z[f"p{i}"], z[f"n{i}"],
                          z[f"t{i}"], z[f"f{i}"]) for i, m in enumerate(meta["materials"])]
    return ModelMesh(meta["key"], parts, tuple(meta["size"]))


def model_mesh(library: Library, model: CatalogModel, cache: Path, default_mtl: str = "",
               max_faces: int | None = None) -> ModelMesh:
    """A normalised model, from the cache when it holds one for this library digest."""
    path = _cache_path(cache, library, model, max_faces, default_mtl)
    if path.is_file():
        try:
            return _load(path)
        except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile):
            pass  # a damaged cache entry is rebuilt
    mesh = build_model_mesh(library, model, default_mtl, max_faces)
    _save(path, mesh)
    return mesh
