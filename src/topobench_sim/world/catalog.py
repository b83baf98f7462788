"""Recipe → World in the catalog style: a building finished from one schedule (world/finish.py),
rooms furnished with catalog models by their kind's programme (world/programmes.py), twins that
copy asset ids, materials and placements, a door in every doorway, windows in outer walls, ceiling
lights, skirting, and the outdoors (ground and sky) seen through the windows."""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from topobench_sim.world.finish import ROLES, ROOM_FLOORS, Finish, choose_finish
from topobench_sim.world.furnish import WINDOW_EVERY, Furnisher, Opening, Room, clear_zones, door_spans, side_length
from topobench_sim.world.furniture import MARGIN, Element, partitions, place_against_wall
from topobench_sim.world.geometry import Box
from topobench_sim.world.layouts import LAYOUT_GENERATORS, RES, WALL_HEIGHT, FloorPlan
from topobench_sim.world.materials import ColourMaterial, ImageMaterial
from topobench_sim.world.pieces import Piece
from topobench_sim.world.programmes import PROGRAMMES, STRIP_KINDS
from topobench_sim.world.recipe import SceneRecipe, TwinSpec
from topobench_sim.world.record import World
from topobench_sim.world.core import (CORE_ID, DOOR_H, FIXED_KINDS, LIFT_ID, NOT_TOURED, SOLID_KINDS, car_plan,
                                      core_fixtures, with_core)
from topobench_sim.world.structure import beyond, check_unmapped, keep_connected, slabs, suite_transforms, wall_sides, walls

LIGHT_SPACING = 2.6  # metres between ceiling lights
OUTDOOR = ("sky", "ground")
_MESHES: dict[tuple[str, str], object] = {}


def model_mesh_of(assets, key: str):
    """The normalised mesh of a catalog model (assets.models), cached in this process."""
    from topobench_sim.assets.install import assets_dir
    from topobench_sim.assets.models import model_mesh

    model = assets.model(key)
    lib = assets.libraries[model.library]
    cache_key = (lib.sha256, key)
    if cache_key not in _MESHES:
        _MESHES[cache_key] = model_mesh(lib, model, assets_dir(), assets.default_mtl)
    return _MESHES[cache_key]


def piece_materials(assets, piece: Piece) -> list[tuple[str, object]]:
    """Per part of a piece's mesh: the world material name it is drawn in, and the part."""
    overrides = dict(piece.materials)
    out = []
    for part in model_mesh_of(assets, piece.model).parts:
        name = overrides.get(part.material.name, overrides.get("*", f"{piece.model}|{part.material.name}"))
        out.append((name, part))
    return out


def model_material(library: str, part) -> ImageMaterial | ColourMaterial:
    """The world material of a model part as its MTL describes it: its texture, else its colour
    (MTL colours are display values, as Sweet Home 3D shows them)."""
    if part.material.texture:
        return ImageMaterial(library, part.material.texture)
    return ColourMaterial(tuple(float(min(1.0, c)) for c in part.material.colour))


def _outer_sides(plan: FloorPlan, index: int) -> str:
    """Sides of a region with no region beyond them: outer walls, where windows go."""
    return "".join(side for side, cells in beyond(plan, index).items() if (cells < 0).all())


def _windows(room: Room, outer: str, finish: Finish, assets) -> list[Opening]:
    """Windows evenly along each outer wall, clear of doors."""
    key = finish.model("window")
    m = assets.model(key)
    r = room.region
    out = []
    for side in outer:
        if side not in room.walls:
            continue
        length = side_length(r, side)
        n = max(1, int(length // WINDOW_EVERY)) if length >= m.width + 0.6 else 0
        for k in range(n):
            along = (k + 0.5) * length / n
            lo_a, hi_a = along - m.width / 2, along + m.width / 2
            c = {"S": r.x0, "N": r.x1, "W": r.y1, "E": r.y0}[side]
            lo, hi = sorted((c + lo_a, c + hi_a) if side in "SE" else (c - hi_a, c - lo_a))
            top = min(m.elevation + m.height, WALL_HEIGHT - 0.12)
            if not room.wall_busy(side, lo, hi, m.elevation, top, doors_pad=0.4):
                out.append(Opening(r.id, side, lo, hi, m.elevation, top))
    return out


def _region_materials(plan: FloorPlan, finish: Finish, rng_of) -> dict[str, dict[str, str]]:
    """Floor, walls, ceiling and door colour of each region, from the schedule; an accent wall or an
    accent door now and then; a corridor the same along its length (accents apart)."""
    rmats: dict[str, dict[str, str]] = {}
    for i, r in enumerate(plan.regions):
        rng = rng_of(i, 1)
        m = {"floor": f"floor-{ROOM_FLOORS.get(r.kind, 'carpet')}", "wall": "wall", "ceiling": "ceiling",
             "door": finish.door_colours[0]}
        p_accent = 0.0 if r.kind in ("cubicle", "aisle") else 0.3
        if finish.accents and rng.random() < p_accent:
            side = "NSEW"[int(rng.integers(4))]
            m[f"wall-{side}"] = finish.accents[int(rng.integers(len(finish.accents)))]
        if rng.random() < 0.15 and len(finish.door_colours) > 3:
            m["door"] = finish.door_colours[3 + int(rng.integers(len(finish.door_colours) - 3))]
        rmats[r.id] = m
    return rmats


def _rooms(plan: FloorPlan, finish: Finish, assets) -> list[Room]:
    """Each region's walls, doors, windows and the floor kept clear."""
    rooms = []
    for i, r in enumerate(plan.regions):
        sides = wall_sides(plan, i)
        if r.kind == "cubicle":  # partitions on every side but the aisle's
            sides = "".join(s for s in "NSEW" if s != r.door_side)
        room = Room(r, sides, door_spans(plan, r))
        room.windows = [] if r.kind in NOT_TOURED else _windows(room, _outer_sides(plan, i), finish, assets)
        strip = {"corridor": 0.5, "aisle": 0.5, "hallway": 0.45}.get(r.kind, 0.0)
        room.taken = clear_zones(r, room.doors, strip)
        rooms.append(room)
    return rooms


def _doors(plan: FloorPlan, rooms: list[Room], rmats, finish: Finish, assets) -> list[Element]:
    """In every doorway of a room: the building's door frame, scaled to the opening, and its door
    leaf hung open at right angles into the room on the building's hinge side, in the room's door
    colour (the leaf is the door model, flattened to a leaf's thickness)."""
    frame_key, leaf_key = finish.model("door-frame"), finish.model("door")
    fm = assets.model(frame_key)
    centre_depth = (fm.wall_distance or 0.0) + (fm.wall_thickness or fm.depth) / 2
    out = []
    for room in rooms:
        r = room.region
        if r.kind == "lift":  # the car's doors are the core's (core_fixtures)
            continue
        for side, lo, hi in room.doors:
            if side != r.door_side:
                continue
            mid = (lo + hi) / 2
            along = {"S": mid - r.x0, "N": r.x1 - mid, "W": r.y1 - mid, "E": mid - r.y0}[side]
            x, y, yaw = place_against_wall(r, side, along, hi - lo, fm.depth)
            n, t = np.array([-math.sin(yaw), math.cos(yaw)]), np.array([math.cos(yaw), math.sin(yaw)])
            back = MARGIN + centre_depth  # the frame's wall part centred on the wall line
            frame = Piece(frame_key, x - n[0] * back, y - n[1] * back, 0.0, yaw, (hi - lo, fm.depth, fm.height))
            width, thick, height = hi - lo - 0.12, 0.045, fm.height - 0.04
            hinge = np.array([x, y]) + t * finish.hinge * ((hi - lo) / 2 - 0.06)
            centre = hinge + n * (width / 2 + 0.02)
            yaw_leaf = yaw + math.pi / 2
            ydir = np.array([-math.sin(yaw_leaf), math.cos(yaw_leaf)])
            o = centre - ydir * thick / 2
            leaf = Piece(leaf_key, float(o[0]), float(o[1]), 0.0, yaw_leaf, (width, thick, height),
                         (("*", rmats[r.id]["door"]),))
            out.append(Element(f"{r.id}/door", r.id, "door", (), False, (frame, leaf)))
    return out


def _window_pieces(rooms: list[Room], finish: Finish, assets) -> list[Element]:
    """A window model in every opening, its wall part in the wall."""
    key = finish.model("window")
    m = assets.model(key)
    centre_depth = (m.wall_distance or 0.0) + (m.wall_thickness or m.depth) / 2
    out = []
    for room in rooms:
        r = room.region
        for k, o in enumerate(room.windows):
            mid = (o.lo + o.hi) / 2
            along = {"S": mid - r.x0, "N": r.x1 - mid, "W": r.y1 - mid, "E": mid - r.y0}[o.side]
            x, y, yaw = place_against_wall(r, o.side, along, o.hi - o.lo, m.depth)
            n = (-math.sin(yaw), math.cos(yaw))
            back = MARGIN + centre_depth
            p = Piece(key, x - n[0] * back, y - n[1] * back, o.bottom, yaw, (o.hi - o.lo, m.depth, o.top - o.bottom))
            out.append(Element(f"{r.id}/window-{k}", r.id, "window", (), False, (p,)))
    return out


def _lights(plan: FloorPlan, finish: Finish, assets, office: bool) -> tuple[list[Element], list[tuple[float, float, float]]]:
    """Ceiling lights on a grid in every region, and the positions their light comes from."""
    key = finish.model("office-light" if office else "home-light")
    m = assets.model(key)
    elements, sources = [], []
    for r in plan.regions:
        if r.kind in SOLID_KINDS:
            continue
        nx = max(1, int(round(r.width / LIGHT_SPACING)))
        ny = max(1, int(round(r.depth / LIGHT_SPACING)))
        if not office:
            nx, ny = (max(1, int(round(r.width / 4.0))), 1) if r.width > r.depth else (1, max(1, int(round(r.depth / 4.0))))
        pieces = []
        yaw = 0.0 if r.width >= r.depth else math.pi / 2
        for i in range(nx):
            for j in range(ny):
                cx, cy = r.x0 + (i + 0.5) * r.width / nx, r.y0 + (j + 0.5) * r.depth / ny
                n = (-math.sin(yaw), math.cos(yaw))
                z = WALL_HEIGHT - m.height - 0.002
                pieces.append(Piece(key, cx - n[0] * m.depth / 2, cy - n[1] * m.depth / 2, z, yaw, (m.width, m.depth, m.height)))
                sources.append((cx, cy, z - 0.03))
        elements.append(Element(f"{r.id}/lights", r.id, "light", (), False, tuple(pieces)))
    return elements, sources


def _twin(twin: TwinSpec, i: int, plan: FloorPlan, elements: dict[str, list[Element]], rmats, finish: Finish,
          recipe: SceneRecipe, assets) -> None:
    """Copy a room (or a suite of regions) into its twin: the same asset ids, materials and
    placements; with fidelity < 1 that share of items (and of floors and walls) swapped for others
    of the same role."""
    moves, turned = suite_transforms(plan, twin, i, recipe.name)
    copy_suite(moves, turned, twin.fidelity, np.random.default_rng([recipe.seed, 1000 + i]), (elements, rmats),
               (elements, rmats), finish, assets)


def copy_suite(moves, turned: bool, fidelity: float, rng: np.random.Generator, source: tuple[dict, dict],
               target: tuple[dict, dict], finish: Finish, assets) -> None:
    """Carry each source region's elements and materials (`source`: by region) into its target region
    (`target`, possibly the same dicts) by its move; then change round((1 − f)·n) of the suite's n
    units — every region's floor, its walls, every item — drawn in a random order over the whole
    suite: another floor of the schedule, an accent paint on the walls, an item swapped for another
    model of its role (a picture for another photo) where one fits. A unit that cannot change passes
    its turn to the next. The core's fittings (FIXED_KINDS) are the same everywhere."""
    (src_el, src_m), (dst_el, dst_m) = source, target
    flip = {"N": "S", "S": "N", "E": "W", "W": "E"}
    suite = []
    for src, dst, move in moves:
        dst_m[dst.id] = {(f"wall-{flip[k[-1]]}" if turned and k.startswith("wall-") else k): v
                         for k, v in src_m[src.id].items()}
        carried = [_moved(e, move, e.id.replace(src.id, dst.id, 1), dst.id) for e in src_el[src.id]]
        suite.append((dst.id, [e for e in carried if e.kind not in FIXED_KINDS],
                      [e for e in carried if e.kind in FIXED_KINDS]))
    units = [(p, u) for p, (_, copies, _) in enumerate(suite) for u in range(2 + len(copies))]
    k = int(round((1.0 - fidelity) * len(units)))
    done = 0
    for idx in rng.permutation(len(units)).tolist():  # units in a random order until k have changed
        if done == k:
            break
        p, u = units[idx]
        rid, copies = suite[p][0], suite[p][1]
        if u == 0:
            dst_m[rid]["floor"] = next(f for f in ("floor-carpet", "floor-wood", "floor-tiles") if f != dst_m[rid]["floor"])
        elif u == 1:
            if not finish.accents:
                continue
            dst_m[rid]["wall"] = finish.accents[int(rng.integers(len(finish.accents)))]
        else:
            swapped = _swapped(copies[u - 2], rng, assets, finish)
            if swapped is None:
                continue  # nothing else fits where it stands: another unit changes instead
            copies[u - 2] = swapped
        done += 1
    for rid, copies, fixed in suite:
        dst_el[rid] = copies + fixed


def _unblock_windows(room: Room, elements: list[Element]) -> None:
    """A twin's copied furniture stands where its source's did, which may be in front of a window
    of the twin's own walls: that window is walled up (real buildings have blank walls), the copy
    stays as it is."""
    def blocked(o) -> bool:
        alone = Room(room.region, room.walls, room.doors, [o])
        return any(alone.meets_window(p.footprint(), p.z, p.top) for e in elements for p in e.pieces)

    room.windows = [o for o in room.windows if not blocked(o)]


def _moved(e: Element, move, new_id: str, region: str) -> Element:
    """An element carried into a twin room by the twin's transform (a function of a Box)."""
    probe = move(Box((0.0, 0.0, 0.0), (1.0, 1.0, 1.0), ""))
    dyaw = probe.yaw
    c, s = math.cos(dyaw), math.sin(dyaw)

    def carry(p: Piece) -> Piece:
        x, y = probe.center[0] + c * p.x - s * p.y, probe.center[1] + s * p.x + c * p.y
        return Piece(p.model, x, y, p.z, p.yaw + dyaw, p.size, p.materials)

    return Element(new_id, region, e.kind, tuple(move(b) for b in e.boxes), e.movable, tuple(carry(p) for p in e.pieces))


def _swapped(e: Element, rng: np.random.Generator, assets, finish: Finish) -> Element | None:
    """An element with its models replaced by other candidates of the same role, each at its own
    catalog size, where it fits inside the box of the model it replaces (same back-centre and
    heading: so it meets nothing the original did not, not even a window above); a model that
    another stands on (a desk under its computer) keeps its place. None where nothing changes."""
    if e.kind == "picture":
        pics = [s for s in finish.surfaces if s.startswith("picture-")]
        new = pics[int(rng.integers(len(pics)))]
        return Element(e.id, e.region, e.kind, e.boxes, e.movable,
                       tuple(Piece(p.model, p.x, p.y, p.z, p.yaw, p.size, (("Picture", new),)) for p in e.pieces))
    pieces, changed = [], False
    for p in e.pieces:
        carries = any(q is not p and abs(q.z - p.top) < 0.02 for q in e.pieces)
        fits = [] if carries else [k for k in ROLES.get(_role_of(p.model), ()) if k != p.model and _fits(assets.model(k), p)]
        if not fits:
            pieces.append(p)
            continue
        key = fits[int(rng.integers(len(fits)))]
        m = assets.model(key)
        pieces.append(Piece(key, p.x, p.y, p.z, p.yaw, (m.width, m.depth, m.height), p.materials))
        changed = True
    return Element(e.id, e.region, e.kind, e.boxes, e.movable, tuple(pieces)) if changed else None


def _fits(model, p: Piece, slack: float = 0.02) -> bool:
    """Whether a catalog model's box fits inside a placed piece's (a few cm of slack)."""
    w, d, h = p.size
    return model.width <= w + slack and model.depth <= d + slack and model.height <= h + slack


@lru_cache(maxsize=1024)
def _role_of(key: str) -> str:
    return next((role for role, keys in ROLES.items() if key in keys), "")


@dataclass
class Draft:
    """A catalog building before its storeys are finished: the plan (with its core), the schedule,
    the rooms (walls, doors, windows) and, on the ground storey, each region's materials and
    elements (twins applied)."""

    recipe: SceneRecipe
    assets: object
    plan: FloorPlan
    finish: Finish
    office: bool
    rooms: list[Room]
    rmats: dict[str, dict[str, str]]
    elements: dict[str, list[Element]]


def build_catalog_world(recipe: SceneRecipe) -> World:
    """Build a world furnished from the installed asset libraries."""
    draft = catalog_draft(recipe)
    if recipe.storeys == 1:
        check_unmapped(draft.plan, recipe)
    return catalog_world(draft, draft.elements, draft.rmats)


def catalog_draft(recipe: SceneRecipe) -> Draft:
    """The schedule, every room's programme, the core's fittings and the twins."""
    from topobench_sim.assets import load_assets
    from topobench_sim.extras import require

    require("sim", "building a catalog world")
    assets = load_assets()
    rng = np.random.default_rng(recipe.seed)
    plan = LAYOUT_GENERATORS[recipe.layout](recipe.size, recipe.rooms, rng)
    if recipe.storeys > 1:
        plan = with_core(plan, recipe.core, recipe.name)
    office = recipe.layout != "apartment"
    finish = choose_finish(assets, recipe.palette, office, recipe.seed)
    rmats = _region_materials(plan, finish, lambda i, k: np.random.default_rng([recipe.seed, i, k]))
    rooms = _rooms(plan, finish, assets)
    elements: dict[str, list[Element]] = {}
    for i, room in enumerate(rooms):
        f = Furnisher(room, assets, finish, np.random.default_rng([recipe.seed, i]), recipe.furniture_density)
        if room.region.kind == "cubicle":
            inner = "".join(s for s in "NSEW" if s != room.region.door_side and s not in wall_sides(plan, i))
            room.elements.append(partitions(room.region, inner, "partition"))
        if room.region.kind not in NOT_TOURED:  # the lift car and the stair hold no programme
            PROGRAMMES.get(room.region.kind, PROGRAMMES["office"])(f)
        elements[room.region.id] = room.elements
    if recipe.storeys > 1:
        _core_fittings(plan, rmats, elements, finish, assets, rooms)
    for i, twin in enumerate(recipe.twins):
        for src, dst in twin.pairs:
            _check_twin(src, dst, i, plan, recipe)
        _twin(twin, i, plan, elements, rmats, finish, recipe, assets)
        for _, target in twin.pairs:
            _unblock_windows(next(r for r in rooms if r.region.id == target), elements[target])
    return Draft(recipe, assets, plan, finish, office, rooms, rmats, elements)


LIFT_STEEL, LIFT_PANEL, LIFT_FLOOR, LIFT_DOORS = "lift-steel", "lift-panel", "lift-floor", "lift-doors"
LIFT_COLOURS = {LIFT_STEEL: (0.72, 0.73, 0.74), LIFT_PANEL: (0.30, 0.31, 0.33), LIFT_FLOOR: (0.26, 0.26, 0.27),
                LIFT_DOORS: (0.58, 0.60, 0.62)}


def _core_fittings(plan: FloorPlan, rmats, elements: dict[str, list[Element]], finish: Finish, assets,
                   rooms: list[Room]) -> None:
    """The car in brushed steel with a dark floor, its handrail and buttons, the landing's steel door
    frame, the stair's fire door in the building's door colour with an exit sign above it."""
    finish.surfaces.update({k: ColourMaterial(v) for k, v in LIFT_COLOURS.items()})
    rmats[LIFT_ID] = {**{k: v for k, v in rmats[LIFT_ID].items() if not k.startswith("wall-")},
                      "wall": LIFT_STEEL, "ceiling": LIFT_STEEL, "floor": LIFT_FLOOR}
    for e in core_fixtures(plan, _lift_materials(finish)):
        elements[e.region].append(e)
    lobby = next(r for r in rooms if r.region.id == CORE_ID)
    door = next(e for e in elements[CORE_ID] if e.kind == "fire-door").boxes[0]
    side = next(s for s in "NSEW" if _against(lobby.region, s, door))
    along = {"S": door.center[0] - lobby.region.x0, "N": lobby.region.x1 - door.center[0],
             "W": lobby.region.y1 - door.center[1], "E": door.center[1] - lobby.region.y0}[side]
    furnisher = Furnisher(lobby, assets, finish, np.random.default_rng(0), 1.0)
    sign = furnisher.at_wall(finish.model("exit-sign"), side, along, z=DOOR_H + 0.1, check=False)
    if sign is not None:
        elements[CORE_ID].append(Element(f"{CORE_ID}/exit-sign", CORE_ID, "fire-door", (), False, (sign,)))


def _against(r, side: str, box: Box) -> bool:
    """Whether a box stands against a region's side."""
    x, y = box.center[:2]
    return {"S": abs(y - r.y0) < 0.2, "N": abs(y - r.y1) < 0.2, "W": abs(x - r.x0) < 0.2, "E": abs(x - r.x1) < 0.2}[side]


def _lift_materials(finish: Finish) -> dict[str, str]:
    """What the lift's fittings are drawn in (core_fixtures)."""
    return {"steel": LIFT_STEEL, "panel": LIFT_PANEL, "doors": LIFT_DOORS, "door": finish.door_colours[0]}


def catalog_world(draft: Draft, elements: dict[str, list[Element]], rmats, plan: FloorPlan | None = None,
                  outdoors: bool = True) -> World:  # long: the build's steps in order, each one call
    """One storey of a drafted building (or, with `plan`, the part of it that plan holds): walls cut
    for windows, floors and ceilings, doors, windows, lights, the walkable grid, the materials used."""
    plan = plan or draft.plan
    assets, finish, recipe = draft.assets, draft.finish, draft.recipe
    held = {r.id for r in plan.regions}
    rooms = [r for r in draft.rooms if r.region.id in held]
    openings = [o for room in rooms for o in room.windows]
    materials = dict(finish.surfaces)
    tile = _tile_of(materials)
    wall_boxes = walls(plan, rmats, openings, "skirting", tile)
    structure = wall_boxes + slabs(plan, rmats, tile) + (_outdoors(plan) if outdoors else [])
    fixtures = _doors(plan, rooms, rmats, finish, assets) + _window_pieces(rooms, finish, assets)
    lights, sources = _lights(plan, finish, assets, draft.office)
    furniture = [e for r in plan.regions for e in elements[r.id]]
    occupancy = lambda els, shape: pieces_occupancy(assets, [p for e in els for p in e.pieces], shape)  # noqa: E731
    furniture, free = keep_connected(plan, furniture + fixtures, wall_boxes, occupancy)
    flat = tuple(furniture + lights)
    used = {b.material for b in structure} | {b.material for e in flat for b in e.boxes}
    for e in flat:
        for p in e.pieces:
            for name, part in piece_materials(assets, p):
                if name not in materials:
                    materials[name] = model_material(assets.model(p.model).library, part)
                used.add(name)
    for key in ROLES["clutter"] + ROLES["person"]:  # what conditions may add
        for part in model_mesh_of(assets, key).parts:
            name = f"{key}|{part.material.name}"
            materials.setdefault(name, model_material(assets.model(key).library, part))
            used.add(name)
    libs = tuple(sorted(assets.digests().items()))
    return World(recipe, plan, {k: materials[k] for k in sorted(used)}, rmats, tuple(structure), flat, tuple(sources),
                 free, libs, OUTDOOR if outdoors else ())


def catalog_storeys(recipe: SceneRecipe) -> tuple[list[World], World]:
    """Every storey of a catalog building — the ground storey, then each above it copied from it as
    one twin suite of all its regions but the lift car, at the storey's fidelity (another carpet, an
    accent wall, other models of the same roles, other pictures) — and the lift car with its doors
    shut."""
    draft = catalog_draft(recipe)
    out = [catalog_world(draft, draft.elements, draft.rmats)]
    moves = [(r, r, lambda b: b) for r in draft.plan.regions if r.id != LIFT_ID]
    for k in range(1, recipe.storeys):
        elements, rmats = dict(draft.elements), {rid: dict(m) for rid, m in draft.rmats.items()}
        copy_suite(moves, False, recipe.fidelity_of_storey(k), np.random.default_rng([recipe.seed, 2000 + k]),
                   (draft.elements, draft.rmats), (elements, rmats), draft.finish, draft.assets)
        out.append(catalog_world(draft, elements, rmats))
    closed = {LIFT_ID: core_fixtures(draft.plan, _lift_materials(draft.finish), closed=True)}
    return out, catalog_world(draft, closed, {LIFT_ID: draft.rmats[LIFT_ID]}, car_plan(draft.plan), outdoors=False)


def _check_twin(source: str, target: str, i: int, plan: FloorPlan, recipe: SceneRecipe) -> None:
    from topobench_sim.errors import InputError

    ids = {r.id for r in plan.regions}
    for key, name in (("source", source), ("target", target)):
        if name not in ids:
            raise InputError(recipe.name, f"twins[{i}].{key}: no region {name!r}", f"regions are {', '.join(sorted(ids))}")


def _tile_of(materials: dict):
    """Metres per texture repeat of a surface material (photographed textures repeat at their size)."""
    return lambda name: getattr(materials.get(name), "repeat", 1.0)


def _outdoors(plan: FloorPlan) -> list[Box]:
    """Ground around the building and a sky on every side and above, seen through the windows."""
    sx, sy = plan.size
    m, h = 30.0, 14.0
    cx, cy = sx / 2, sy / 2
    out = [Box((cx, cy, -0.08), (sx + 2 * m, sy + 2 * m, 0.06), "ground", 0.0, 1.2)]
    for dx, dy, w, d in ((-(sx / 2 + m), 0.0, 0.1, sy + 2 * m), (sx / 2 + m, 0.0, 0.1, sy + 2 * m),
                         (0.0, -(sy / 2 + m), sx + 2 * m, 0.1), (0.0, sy / 2 + m, sx + 2 * m, 0.1)):
        out.append(Box((cx + dx, cy + dy, h / 2 - 1.0), (w, d, h), "sky", 0.0, 12.0))
    out.append(Box((cx, cy, h - 1.0), (sx + 2 * m, sy + 2 * m, 0.1), "sky", 0.0, 12.0))
    return out


def pieces_occupancy(assets, pieces: list[Piece], shape: tuple[int, int]) -> np.ndarray:
    """Grid cells (RES) under any part of a piece lower than 1 m: its triangles projected on the floor."""
    import cv2

    grid = np.zeros(shape, np.uint8)
    for p in pieces:
        mesh = model_mesh_of(assets, p.model)
        mat = p.matrix(mesh.size)
        polys = []
        for part in mesh.parts:
            tri = part.positions[part.faces]  # (m, 3, 3) item frame
            low = tri[:, :, 2].min(axis=1) * (p.size[2] / max(mesh.size[2], 1e-9)) + p.z < 1.0
            if not low.any():
                continue
            xy = np.einsum("ij,mkj->mki", mat[:2, :3], tri[low]) + mat[:2, 3]
            polys.append(np.round(xy / RES * 8).astype(np.int32))  # 3 fractional bits
        if polys:
            cv2.fillPoly(grid, list(np.concatenate(polys)), 1, lineType=cv2.LINE_8, shift=3)
    return grid.astype(bool)

