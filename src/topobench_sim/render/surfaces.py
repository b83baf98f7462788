"""What a renderer draws of a world under a condition: triangle batches per material and, for a
catalog world, the light baked into every vertex (render/bake.py); a procedural world is lit by the
renderer's own lights instead. One place, so that every backend, the export and the benchmarks
draw the same thing."""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass

import numpy as np

from topobench_sim.world.conditions import CLOUD_DRIFT_SEED, Condition, apply_condition
from topobench_sim.world.geometry import MeshBatch
from topobench_sim.world.meshes import box_batches, merge, piece_batches
from topobench_sim.world.record import World

CHUNK = 6.0  # metres: the side of the square columns the renderer culls by
SUBDIVIDE = 0.5  # metres: the longest edge of a wall, floor or ceiling quad that carries baked light
_KEPT: OrderedDict[tuple, "Surfaces"] = OrderedDict()


@dataclass
class Surfaces:
    """Batches per material (sorted) and, when baked, the vertex colours of each (n, 4)."""

    batches: dict[str, MeshBatch]
    colours: dict[str, np.ndarray] | None

    @property
    def baked(self) -> bool:  # noqa: D102
        return self.colours is not None

    @property
    def triangles(self) -> int:  # noqa: D102
        return sum(len(b.faces) for b in self.batches.values())

    def chunks(self, size: float = CHUNK) -> list[tuple[np.ndarray, "Surfaces"]]:
        """The surfaces cut into square columns `size` metres wide (each triangle where its centre
        is; the outdoors, larger than the building, is one chunk), each with its bounding box
        (2, 3): what the renderer culls against the view."""
        cells: dict[tuple, dict[str, np.ndarray]] = {}
        for name, b in self.batches.items():
            centre = b.positions[b.faces].mean(axis=1)
            key = np.floor(centre[:, :2] / size).astype(np.int64)
            big = (np.abs(b.positions[b.faces][:, :, :2] - centre[:, None, :2]).max(axis=(1, 2)) > size)
            key[big] = np.iinfo(np.int64).min  # triangles larger than a chunk go together
            for k in np.unique(key, axis=0):
                sel = np.all(key == k, axis=1)
                cells.setdefault(tuple(k), {})[name] = sel
        out = []
        for k in sorted(cells):
            batches, colours = {}, {} if self.colours is not None else None
            for name, sel in cells[k].items():
                b = self.batches[name]
                faces = b.faces[sel]
                used, inv = np.unique(faces, return_inverse=True)
                batches[name] = MeshBatch(b.positions[used], b.normals[used], b.uvs[used], inv.reshape(-1, 3))
                if colours is not None:
                    colours[name] = self.colours[name][used]
            pos = np.concatenate([b.positions for b in batches.values()])
            out.append((np.stack([pos.min(axis=0), pos.max(axis=0)]), Surfaces(batches, colours)))
        return out


def _catalog_parts(world: World, condition: Condition, route_xy) -> tuple[dict, dict, dict]:
    """A catalog world's triangles under a condition, in the three groups light treats apart: what
    the bake lights, the glowing light fittings, the sky and ground outside."""
    from topobench_sim.assets import load_assets

    assets = load_assets()
    elements = apply_condition(world.elements, condition, world.plan.regions, "clutter", world, route_xy)
    lights = [e for e in elements if e.kind == "light"]
    rest = [e for e in elements if e.kind != "light"]
    outdoor = [b for b in world.structure if b.material in world.outdoor]
    indoor = [b for b in world.structure if b.material not in world.outdoor] + [b for e in rest for b in e.boxes]
    lit = merge(box_batches(indoor, SUBDIVIDE), piece_batches(assets, [p for e in rest for p in e.pieces]))
    return lit, piece_batches(assets, [p for e in lights for p in e.pieces]), drift_clouds(box_batches(outdoor), condition)


def drift_clouds(outdoor: dict[str, MeshBatch], condition: Condition) -> dict[str, MeshBatch]:
    """The outdoors with the sky's texture shifted by a fraction of its repeat drawn from the
    condition's seed: clouds move between visits, so a window's patch of sky is no landmark; the
    ground stays put."""
    if "sky" not in outdoor:
        return outdoor
    shift = np.random.default_rng([condition.seed, CLOUD_DRIFT_SEED]).random(2).astype(np.float32)
    b = outdoor["sky"]
    return {**outdoor, "sky": MeshBatch(b.positions, b.normals, b.uvs + shift, b.faces)}


def geometry(world: World, condition: Condition | None = None) -> dict[str, MeshBatch]:
    """The triangles a renderer draws of a world under a condition (default the plain day),
    without baking light: what an export needs."""
    condition = condition or Condition()
    if world.recipe.style == "catalog":
        return merge(*_catalog_parts(world, condition, None))
    return box_batches(world.boxes(apply_condition(world.elements, condition, world.plan.regions, "clutter")))


def _catalog(world: World, condition: Condition, route_xy) -> Surfaces:
    from topobench_sim.render.bake import bake_terms, emissive_colours, outdoor_colours, vertex_colours

    lit, fittings, sky = _catalog_parts(world, condition, route_xy)
    light = condition.resolved_lighting()
    colours = vertex_colours(bake_terms(lit, list(lit.values()), np.array(world.lights), light), light, condition.intensity)
    glow = np.minimum(np.array(light.lamp_colour) * 1.6 * condition.intensity, 1.6)
    parts = [(lit, colours), (fittings, emissive_colours(fittings, glow)), (sky, outdoor_colours(sky, light))]
    batches = merge(*(p[0] for p in parts))
    merged: dict[str, list[np.ndarray]] = {}
    for group, cols in parts:  # the same order merge() concatenated the batches in
        for name in group:
            merged.setdefault(name, []).append(cols[name])
    return Surfaces(batches, {n: np.concatenate(merged[n]) for n in batches})


def surfaces(world: World, condition: Condition, route_xy: np.ndarray | None = None) -> Surfaces:
    """The world's surfaces under `condition` (people, if the condition has them, stand beside
    `route_xy`; clutter and moved objects keep off it). The last few are kept: another traversal
    of the same world, condition and route bakes nothing."""
    # people stand beside the route; moved objects and clutter keep off it
    by_route = world.recipe.style == "catalog" and (condition.people or condition.clutter or condition.moved)
    route_key = np.asarray(route_xy).tobytes() if route_xy is not None and by_route else b""
    key = (id(world), condition, route_key)
    if key in _KEPT and _KEPT[key][0] is world:
        _KEPT.move_to_end(key)
        return _KEPT[key][1]
    if world.recipe.style == "catalog":
        out = _catalog(world, condition, route_xy)
    else:
        out = Surfaces(geometry(world, condition), None)
    _KEPT[key] = (world, out)
    while len(_KEPT) > 2:
        _KEPT.popitem(last=False)
    return out
