"""Recipe → World. The procedural style (boxes and procedural textures, for fast tests) is built
here; the catalog style (world/catalog.py) furnishes buildings from the asset libraries."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from topobench_sim.world.furniture import Element, furnish, partitions, poster
from topobench_sim.world.geometry import Box
from topobench_sim.world.layouts import LAYOUT_GENERATORS, WALL_HEIGHT, FloorPlan, Region
from topobench_sim.world.record import ROBOT_RADIUS, World  # noqa: F401  (World: the built world, re-exported)
from topobench_sim.world.recipe import SceneRecipe, TwinSpec
from topobench_sim.world.core import (CORE_ID, FIXED_KINDS, LIFT_ID, NOT_TOURED, SOLID_KINDS, car_plan, core_fixtures,
                                      with_core)
from topobench_sim.world.structure import check_unmapped, keep_connected, slabs, suite_transforms, wall_sides, walls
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
    """Copy a twin's region (or suite of regions) into its target(s), changing a share of the units."""
    moves, _ = suite_transforms(plan, twin, i, recipe.name)
    copy_suite(moves, twin.fidelity, np.random.default_rng([recipe.seed, 1000 + i]), (elements, rmats),
               (elements, rmats), mats)


def copy_suite(moves, fidelity: float, rng: np.random.Generator, source: tuple[dict, dict], target: tuple[dict, dict],
               mats: _Materials) -> None:
    """Carry the elements and materials of each source region (`source`: elements and materials by
    region) into its target region (`target`, which may be the same dicts) by its move; then change
    round((1 − f)·n) of the suite's n units — every region's floor and walls, every item — drawn
    over the whole suite: an item moved within its room, retextured or left out, a poster or a
    floor or wall another texture. The core's fittings (FIXED_KINDS) are the same everywhere."""
    (src_el, src_m), (dst_el, dst_m) = source, target
    copies, fixed = [], []
    for src, dst, move in moves:
        dst_m[dst.id] = dict(src_m[src.id])
        carried = [Element(e.id.replace(src.id, dst.id, 1), dst.id, e.kind, tuple(move(b) for b in e.boxes), e.movable)
                   for e in src_el[src.id]]
        copies.append([e for e in carried if e.kind not in FIXED_KINDS])
        fixed.append([e for e in carried if e.kind in FIXED_KINDS])
    n_units = sum(2 + len(c) for c in copies)
    k = int(round((1.0 - fidelity) * n_units))
    changed = set(rng.permutation(n_units)[:k].tolist())
    offset = 0
    for (_, dst, _), cs, keep in zip(moves, copies, fixed):
        kept = []
        for idx, e in enumerate(cs):
            if offset + idx + 2 not in changed:
                kept.append(e)
            else:
                kept += _changed(e, dst, rng, mats)
        for slot, idx in (("floor", 0), ("wall", 1)):
            if offset + idx in changed:
                kinds = FLOOR_KINDS if slot == "floor" else WALL_KINDS
                dst_m[dst.id][slot] = mats.new(kinds[int(rng.integers(len(kinds)))], rng)
        dst_el[dst.id] = kept + keep
        offset += 2 + len(cs)


def _changed(e: Element, dst: Region, rng: np.random.Generator, mats: _Materials) -> list[Element]:
    """A copied item changed: a poster another picture; anything else moved within its room (left
    out if the shift takes it through a wall), retextured, or left out."""
    if e.kind == "poster":
        name = mats.new("poster", rng)
        return [Element(e.id, e.region, e.kind, tuple(Box(b.center, b.size, name, b.yaw, b.tile) for b in e.boxes),
                        e.movable)]
    action = int(rng.integers(3))
    if action == 0:  # moved within the room (left out if the shift would take it through a wall)
        dx, dy = rng.uniform(-1.0, 1.0, 2)
        boxes = tuple(b.moved(float(dx), float(dy)) for b in e.boxes)
        fp = np.concatenate([b.footprint() for b in boxes])
        if (fp[:, 0].min() >= dst.x0 and fp[:, 0].max() <= dst.x1 and fp[:, 1].min() >= dst.y0
                and fp[:, 1].max() <= dst.y1):
            return [Element(e.id, e.region, e.kind, boxes, e.movable)]
        return []
    if action == 1:  # retextured
        fresh: dict[str, str] = {}
        boxes = []
        for b in e.boxes:
            if b.material not in fresh:
                fresh[b.material] = mats.new(mats.specs[b.material].kind, rng)
            boxes.append(Box(b.center, b.size, fresh[b.material], b.yaw, b.tile))
        return [Element(e.id, e.region, e.kind, tuple(boxes), e.movable)]
    return []  # action 2: missing


def build_world(recipe: SceneRecipe) -> World:
    """Build the world a recipe describes; the same recipe (and asset libraries) give the same world."""
    if recipe.style == "catalog":
        from topobench_sim.world.catalog import build_catalog_world

        return build_catalog_world(recipe)
    return _build_procedural(recipe)


def _build_procedural(recipe: SceneRecipe) -> World:
    """Boxes and procedural textures: the style of fast tests (`tiny`)."""
    draft = procedural_draft(recipe)
    if recipe.storeys == 1:
        check_unmapped(draft.plan, recipe)
    return procedural_world(draft, draft.elements, draft.rmats)


@dataclass
class Draft:
    """A procedural building before its storeys are finished: the plan (with its core), the
    materials, and each region's materials and elements on the ground storey (twins applied)."""

    recipe: SceneRecipe
    plan: FloorPlan
    mats: _Materials
    rmats: dict[str, dict[str, str]]
    elements: dict[str, list[Element]]


def procedural_draft(recipe: SceneRecipe) -> Draft:
    """Every region's materials, posters and furniture, then the twins."""
    rng = np.random.default_rng(recipe.seed)
    plan = LAYOUT_GENERATORS[recipe.layout](recipe.size, recipe.rooms, rng)
    if recipe.storeys > 1:
        plan = with_core(plan, recipe.core, recipe.name)
    mats = _Materials(recipe.palette)
    rmats: dict[str, dict[str, str]] = {}
    elements: dict[str, list[Element]] = {}
    for i, region in enumerate(plan.regions):
        rrng = np.random.default_rng([recipe.seed, i])
        rmats[region.id] = _region_materials(mats, rrng)
        first = next(r for r in plan.regions if r.group and r.group == region.group and r.kind == region.kind) \
            if region.group and region.kind in ("corridor", "aisle", "hallway") else region
        if first.id != region.id:  # a corridor looks the same along its length
            for slot in ("floor", "wall", "ceiling"):
                rmats[region.id][slot] = rmats[first.id][slot]
        if region.kind in NOT_TOURED:  # the lift car and the stair: no posters, no furniture
            elements[region.id] = []
            continue
        clear = [(d.x0 - 0.5, d.y0 - 0.9, d.x1 + 0.5, d.y1 + 0.9) for d in plan.doors]
        sides = wall_sides(plan, i)
        extra: list[Element] = []
        if region.kind == "cubicle":  # low partitions on every side but the one facing the aisle
            inner = "".join(s for s in "NSEW" if s != region.door_side and s not in sides)
            extra.append(partitions(region, inner, rmats[region.id]["paint"]))
            sides = "".join(s for s in "NSEW" if s != region.door_side)
        elements[region.id] = extra + _posters(region, rmats[region.id], mats, rrng, sides) + furnish(
            region, rmats[region.id], recipe.furniture_density, clear, rrng, sides)
    if recipe.storeys > 1:
        _core_fittings(plan, rmats, elements, mats, recipe.seed)
    for i, twin in enumerate(recipe.twins):
        _apply_twin(twin, i, plan, elements, rmats, mats, recipe)
    return Draft(recipe, plan, mats, rmats, elements)


def _lift_materials(rmats: dict[str, dict[str, str]]) -> dict[str, str]:
    """What the lift's fittings are drawn in (core_fixtures)."""
    return {"steel": rmats[LIFT_ID]["wall"], "panel": rmats[LIFT_ID]["metal"], "doors": rmats[LIFT_ID]["screen"],
            "door": rmats[CORE_ID]["wood"]}


def _core_fittings(plan: FloorPlan, rmats: dict[str, dict[str, str]], elements: dict[str, list[Element]],
                   mats: _Materials, seed: int) -> None:
    """The car in steel (one plain grey for walls, ceiling and the fittings, a grey speckled floor),
    the landing's door frame and the stair's fire door."""
    steel, floor = "lift-steel", "lift-floor"
    mats.specs[steel] = TextureSpec("plain", seed, "neutral")  # greys: a steel car, whatever the palette
    mats.specs[floor] = TextureSpec("noise", seed + 1, "neutral")
    rmats[LIFT_ID].update({"wall": steel, "ceiling": steel, "floor": floor})
    for e in core_fixtures(plan, _lift_materials(rmats)):
        elements[e.region].append(e)


def procedural_world(draft: Draft, elements: dict[str, list[Element]], rmats: dict[str, dict[str, str]],
                     plan: FloorPlan | None = None) -> World:
    """One storey of a drafted building (or, with `plan`, the part of it that plan holds): walls,
    floors and ceilings, the walkable grid, lamps."""
    plan = plan or draft.plan
    wall_boxes = walls(plan, rmats)
    structure = wall_boxes + slabs(plan, rmats, {"floor": 1.0, "ceiling": 2.0})
    flat = [e for r in plan.regions for e in elements[r.id]]
    flat, free = keep_connected(plan, flat, wall_boxes)
    lights = tuple((r.center[0], r.center[1], WALL_HEIGHT - 0.2) for r in plan.regions if r.kind not in SOLID_KINDS)
    used = {b.material for b in structure} | {b.material for e in flat for b in e.boxes}
    used.add(_clutter_material(draft.mats))
    return World(draft.recipe, plan, {k: v for k, v in sorted(draft.mats.specs.items()) if k in used}, rmats,
                 tuple(structure), tuple(flat), lights, free)


def procedural_storeys(recipe: SceneRecipe) -> tuple[list[World], World]:
    """Every storey of a procedural building — the ground storey, then each above it copied from it
    as one twin suite of all its regions but the lift, at the storey's fidelity — and the lift car
    with its doors shut (what a ride sees)."""
    draft = procedural_draft(recipe)
    out = [procedural_world(draft, draft.elements, draft.rmats)]
    moves = [(r, r, lambda b: b) for r in draft.plan.regions if r.id != LIFT_ID]
    for k in range(1, recipe.storeys):
        elements, rmats = dict(draft.elements), {rid: dict(m) for rid, m in draft.rmats.items()}
        copy_suite(moves, recipe.fidelity_of_storey(k), np.random.default_rng([recipe.seed, 2000 + k]),
                   (draft.elements, draft.rmats), (elements, rmats), draft.mats)
        out.append(procedural_world(draft, elements, rmats))
    car = car_plan(draft.plan)
    closed = {LIFT_ID: core_fixtures(draft.plan, _lift_materials(draft.rmats), closed=True)}
    return out, procedural_world(draft, closed, {LIFT_ID: draft.rmats[LIFT_ID]}, car)


def _clutter_material(mats: _Materials) -> str:
    name = "clutter"
    mats.specs[name] = TextureSpec("noise", 99, "mixed")
    return name


def clutter_material() -> str:
    """Material of the boxes a condition adds."""
    return "clutter"
