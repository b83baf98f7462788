"""Recipe → World. The procedural style (boxes and procedural textures, for fast tests) is built
here; the catalog style (world/catalog.py) furnishes buildings from the asset libraries."""

from __future__ import annotations

import numpy as np

from topobench_sim.errors import InputError
from topobench_sim.world.furniture import Element, furnish, partitions, poster
from topobench_sim.world.geometry import Box
from topobench_sim.world.layouts import LAYOUT_GENERATORS, WALL_HEIGHT, FloorPlan, Region
from topobench_sim.world.record import ROBOT_RADIUS, World  # noqa: F401  (World: the built world, re-exported)
from topobench_sim.world.recipe import SceneRecipe, TwinSpec
from topobench_sim.world.structure import check_unmapped, keep_connected, slabs, twin_transform, wall_sides, walls
from topobench_sim.world.textures import TextureSpec
OBJECT_SLOTS = {"wood": "wood", "metal": "noise", "fabric": "carpet", "paint": "noise", "books": "wallpaper",
                "pot": "noise", "leaves": "carpet", "screen": "plain", "stone": "tiles"}
FLOOR_KINDS = ("tiles", "wood", "carpet")
WALL_KINDS = ("wallpaper", "noise", "plain", "tiles")


class _Materials:
    def __init__(self, palette: str) -> None:
        self.palette = palette
        self.specs: dict[str, TextureSpec] = {}

    def new(self, kind: str, rng: np.random.Generator) -> str:
        seed = int(rng.integers(2**31))
        name = f"{kind}-{seed}"
        self.specs[name] = TextureSpec(kind, seed, self.palette)
        return name


def _region_materials(mats: _Materials, rng: np.random.Generator) -> dict[str, str]:
    m = {"floor": mats.new(FLOOR_KINDS[int(rng.integers(len(FLOOR_KINDS)))], rng),
         "wall": mats.new(WALL_KINDS[int(rng.integers(len(WALL_KINDS)))], rng),
         "ceiling": mats.new("plain", rng)}
    for slot, kind in OBJECT_SLOTS.items():
        m[slot] = mats.new(kind, rng)
    return m


def _posters(region: Region, m: dict[str, str], mats: _Materials, rng: np.random.Generator,
             sides: str = "NSEW") -> list[Element]:
    walls = [s for s in sides if s != region.door_side]
    out = []
    n = 1 + int(rng.random() < 0.5) if region.kind not in ("corridor", "aisle", "hallway") else int(rng.random() < 0.6)
    for i in range(n):
        side = walls[int(rng.integers(len(walls)))]
        length = region.width if side in "NS" else region.depth
        if length < 1.4:
            continue
        name = mats.new("poster", rng)
        m[f"poster{i}"] = name
        out.append(poster(region, side, float(rng.uniform(0.6, length - 0.6)), name, i))
    return out


def _apply_twin(twin: TwinSpec, i: int, plan: FloorPlan, elements: dict[str, list[Element]],
                rmats: dict[str, dict[str, str]], mats: _Materials, recipe: SceneRecipe) -> None:
    ids = {r.id for r in plan.regions}
    for key in ("source", "target"):
        if getattr(twin, key) not in ids:
            raise InputError(recipe.name, f"twins[{i}].{key}: no region {getattr(twin, key)!r}",
                             f"regions are {', '.join(sorted(ids))}")
    src, dst = plan.region(twin.source), plan.region(twin.target)
    move = twin_transform(src, dst, recipe.name, i)
    rmats[dst.id] = dict(rmats[src.id])
    copies = [Element(e.id.replace(src.id, dst.id, 1), dst.id, e.kind, tuple(move(b) for b in e.boxes), e.movable)
              for e in elements[src.id]]
    rng = np.random.default_rng([recipe.seed, 1000 + i])
    units = ["floor", "wall"] + [e.id for e in copies]
    k = int(round((1.0 - twin.fidelity) * len(units)))
    changed = set(rng.permutation(len(units))[:k].tolist())
    kept = []
    for idx, e in enumerate(copies):
        if idx + 2 not in changed:
            kept.append(e)
            continue
        if e.kind == "poster":
            name = mats.new("poster", rng)
            kept.append(Element(e.id, e.region, e.kind, tuple(Box(b.center, b.size, name, b.yaw, b.tile) for b in e.boxes),
                                e.movable))
            continue
        action = int(rng.integers(3))
        if action == 0:  # moved within the room (left out if the shift would take it through a wall)
            dx, dy = rng.uniform(-1.0, 1.0, 2)
            boxes = tuple(b.moved(float(dx), float(dy)) for b in e.boxes)
            fp = np.concatenate([b.footprint() for b in boxes])
            if (fp[:, 0].min() >= dst.x0 and fp[:, 0].max() <= dst.x1 and fp[:, 1].min() >= dst.y0
                    and fp[:, 1].max() <= dst.y1):
                kept.append(Element(e.id, e.region, e.kind, boxes, e.movable))
        elif action == 1:  # retextured
            fresh: dict[str, str] = {}
            boxes = []
            for b in e.boxes:
                if b.material not in fresh:
                    fresh[b.material] = mats.new(mats.specs[b.material].kind, rng)
                boxes.append(Box(b.center, b.size, fresh[b.material], b.yaw, b.tile))
            kept.append(Element(e.id, e.region, e.kind, tuple(boxes), e.movable))
        # action 2: missing
    for slot, idx in (("floor", 0), ("wall", 1)):
        if idx in changed:
            kinds = FLOOR_KINDS if slot == "floor" else WALL_KINDS
            rmats[dst.id][slot] = mats.new(kinds[int(rng.integers(len(kinds)))], rng)
    elements[dst.id] = kept


def build_world(recipe: SceneRecipe) -> World:
    """Build the world a recipe describes; the same recipe (and asset libraries) give the same world."""
    if recipe.style == "catalog":
        from topobench_sim.world.catalog import build_catalog_world

        return build_catalog_world(recipe)
    return _build_procedural(recipe)


def _build_procedural(recipe: SceneRecipe) -> World:
    """Boxes and procedural textures: the style of fast tests (`tiny`)."""
    rng = np.random.default_rng(recipe.seed)
    plan = LAYOUT_GENERATORS[recipe.layout](recipe.size, recipe.rooms, rng)
    mats = _Materials(recipe.palette)
    rmats: dict[str, dict[str, str]] = {}
    elements: dict[str, list[Element]] = {}
    walls_of: dict[str, str] = {}
    for i, region in enumerate(plan.regions):
        rrng = np.random.default_rng([recipe.seed, i])
        rmats[region.id] = _region_materials(mats, rrng)
        first = next(r for r in plan.regions if r.group and r.group == region.group and r.kind == region.kind) \
            if region.group and region.kind in ("corridor", "aisle", "hallway") else region
        if first.id != region.id:  # a corridor looks the same along its length
            for slot in ("floor", "wall", "ceiling"):
                rmats[region.id][slot] = rmats[first.id][slot]
        clear = [(d.x0 - 0.5, d.y0 - 0.9, d.x1 + 0.5, d.y1 + 0.9) for d in plan.doors]
        sides = wall_sides(plan, i)
        extra: list[Element] = []
        if region.kind == "cubicle":  # low partitions on every side but the one facing the aisle
            inner = "".join(s for s in "NSEW" if s != region.door_side and s not in sides)
            extra.append(partitions(region, inner, rmats[region.id]["paint"]))
            sides = "".join(s for s in "NSEW" if s != region.door_side)
        walls_of[region.id] = sides
        elements[region.id] = extra + _posters(region, rmats[region.id], mats, rrng, sides) + furnish(
            region, rmats[region.id], recipe.furniture_density, clear, rrng, sides)
    for i, twin in enumerate(recipe.twins):
        _apply_twin(twin, i, plan, elements, rmats, mats, recipe)
    check_unmapped(plan, recipe)
    wall_boxes = walls(plan, rmats)
    structure = wall_boxes + slabs(plan, rmats, {"floor": 1.0, "ceiling": 2.0})
    flat = [e for r in plan.regions for e in elements[r.id]]
    flat, free = keep_connected(plan, flat, wall_boxes)
    lights = tuple((r.center[0], r.center[1], WALL_HEIGHT - 0.2) for r in plan.regions)
    used = {b.material for b in structure} | {b.material for e in flat for b in e.boxes}
    used.add(_clutter_material(mats))
    return World(recipe, plan, {k: v for k, v in sorted(mats.specs.items()) if k in used}, rmats, tuple(structure),
                 tuple(flat), lights, free)


def _clutter_material(mats: _Materials) -> str:
    name = "clutter"
    mats.specs[name] = TextureSpec("noise", 99, "mixed")
    return name


def clutter_material() -> str:
    """Material of the boxes a condition adds."""
    return "clutter"
