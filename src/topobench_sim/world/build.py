"""Recipe → World: floor plan, materials, furniture, twins, walls, lights and the walkable grid."""

from __future__ import annotations

import fnmatch
import math
from dataclasses import dataclass

import numpy as np
from scipy.ndimage import binary_erosion

from topobench_sim.errors import InputError
from topobench_sim.world.furniture import Element, furnish, partitions, poster
from topobench_sim.world.geometry import Box
from topobench_sim.world.layouts import LAYOUT_GENERATORS, RES, WALL_HEIGHT, FloorPlan, Region
from topobench_sim.world.recipe import SceneRecipe, TwinSpec
from topobench_sim.world.textures import TextureSpec

ROBOT_RADIUS = 0.25
WALL_T = 0.05
OBJECT_SLOTS = {"wood": "wood", "metal": "noise", "fabric": "carpet", "paint": "noise", "books": "wallpaper",
                "pot": "noise", "leaves": "carpet", "screen": "plain", "stone": "tiles"}
FLOOR_KINDS = ("tiles", "wood", "carpet")
WALL_KINDS = ("wallpaper", "noise", "plain", "tiles")


@dataclass(frozen=True)
class World:
    """A built world. `free` is the walkable grid (RES metres a cell, row = y) for a robot of ROBOT_RADIUS."""

    recipe: SceneRecipe
    plan: FloorPlan
    materials: dict[str, TextureSpec]
    region_materials: dict[str, dict[str, str]]
    structure: tuple[Box, ...]
    elements: tuple[Element, ...]
    lights: tuple[tuple[float, float, float], ...]
    free: np.ndarray

    def boxes(self, elements: tuple[Element, ...] | None = None) -> list[Box]:
        """Every box of the world (structure plus the given or the world's own elements)."""
        return list(self.structure) + [b for e in (self.elements if elements is None else elements) for b in e.boxes]

    def unmapped_regions(self) -> tuple[str, ...]:
        """Regions the recipe's `unmapped` patterns name: a wing that mapping traversals never enter,
        so that whole test sequences can run where the map has never been (novel places)."""
        return tuple(r.id for r in self.plan.regions if any(fnmatch.fnmatchcase(r.id, p) for p in self.recipe.unmapped))

    def region_at(self, x: float, y: float) -> Region | None:
        """The region containing a point."""
        for r in self.plan.regions:
            if r.x0 <= x < r.x1 and r.y0 <= y < r.y1:
                return r
        return None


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


def wall_sides(plan: FloorPlan, index: int) -> str:
    """The sides of a region that are walls: on the plan's edge or next to a region of another group."""
    r = plan.regions[index]
    lab = np.pad(plan.labels(), 1, constant_values=-1)
    y0, y1 = int(round(r.y0 / RES)) + 1, int(round(r.y1 / RES)) + 1
    x0, x1 = int(round(r.x0 / RES)) + 1, int(round(r.x1 / RES)) + 1
    outside = {"N": lab[y1, x0:x1], "S": lab[y0 - 1, x0:x1], "E": lab[y0:y1, x1], "W": lab[y0:y1, x0 - 1]}
    out = ""
    for side, cells in outside.items():
        neighbours = [c for c in cells if c >= 0 and (not r.group or plan.regions[c].group != r.group)]
        if (cells < 0).all() or len(neighbours) == len(cells):
            out += side
    return out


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


def _twin_transform(src: Region, dst: Region, recipe_name: str, i: int):
    if abs(src.width - dst.width) > 0.05 or abs(src.depth - dst.depth) > 0.05:
        raise InputError(recipe_name, f"twins[{i}]: {src.id} is {src.width:.2f}×{src.depth:.2f} m but {dst.id} is "
                         f"{dst.width:.2f}×{dst.depth:.2f} m", "twin regions must have the same size")
    (sx, sy), (tx, ty) = src.center, dst.center
    if src.door_side == dst.door_side:
        return lambda b: b.moved(tx - sx, ty - sy)
    if {src.door_side, dst.door_side} in ({"N", "S"}, {"E", "W"}):
        return lambda b: b.moved(tx - sx, ty - sy, math.pi, pivot=(sx, sy))
    raise InputError(recipe_name, f"twins[{i}]: doors of {src.id} and {dst.id} are on unrelated walls",
                     "pick regions whose doors face the same or opposite ways")


def _apply_twin(twin: TwinSpec, i: int, plan: FloorPlan, elements: dict[str, list[Element]],
                rmats: dict[str, dict[str, str]], mats: _Materials, recipe: SceneRecipe) -> None:
    ids = {r.id for r in plan.regions}
    for key in ("source", "target"):
        if getattr(twin, key) not in ids:
            raise InputError(recipe.name, f"twins[{i}].{key}: no region {getattr(twin, key)!r}",
                             f"regions are {', '.join(sorted(ids))}")
    src, dst = plan.region(twin.source), plan.region(twin.target)
    move = _twin_transform(src, dst, recipe.name, i)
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


def _check_unmapped(plan: FloorPlan, recipe: SceneRecipe) -> None:
    ids = [r.id for r in plan.regions]
    for p in recipe.unmapped:
        if not fnmatch.filter(ids, p):
            raise InputError(recipe.name, f"field 'unmapped': {p!r} names no region", f"regions are {', '.join(ids)}")
    if all(any(fnmatch.fnmatchcase(i, p) for p in recipe.unmapped) for i in ids):
        raise InputError(recipe.name, "field 'unmapped': every region is unmapped", "leave a part of the world to map")


def _walls(plan: FloorPlan, rmats: dict[str, dict[str, str]]) -> list[Box]:
    lab = np.pad(plan.labels(), 1, constant_values=-1)
    groups = [r.group for r in plan.regions]

    def open_between(a: int, b: int, x: float, y: float) -> bool:
        if a < 0 or b < 0:
            return False
        if groups[a] and groups[a] == groups[b]:
            return True
        return any(d.x0 <= x <= d.x1 and d.y0 <= y <= d.y1 for d in plan.doors)

    boxes: list[Box] = []
    ny, nx = lab.shape
    for axis in (0, 1):  # 0: boundaries between columns (walls along y); 1: between rows (walls along x)
        a = lab[:, :-1] if axis == 0 else lab[:-1, :]
        b = lab[:, 1:] if axis == 0 else lab[1:, :]
        n_lines, n_cells = (nx - 1, ny) if axis == 0 else (ny - 1, nx)
        for line in range(n_lines):
            run_start = None
            key = None
            for cell in range(n_cells + 1):
                if cell < n_cells:
                    la, lb = (a[cell, line], b[cell, line]) if axis == 0 else (a[line, cell], b[line, cell])
                    pos_line = line * RES  # padded grid: boundary `line` sits at coordinate line·RES − 0 offset
                    pos_cell = (cell - 0.5) * RES
                    x, y = (pos_line, pos_cell) if axis == 0 else (pos_cell, pos_line)
                    wall = la != lb and not open_between(int(la), int(lb), x, y)
                    k = (int(la), int(lb)) if wall else None
                else:
                    k = None
                if k != key:
                    if key is not None:
                        _emit(boxes, axis, line * RES, (run_start - 1) * RES, (cell - 1) * RES, key, plan, rmats)
                    run_start, key = cell, k
    return boxes


def _emit(boxes: list[Box], axis: int, at: float, s0: float, s1: float, labels: tuple[int, int], plan: FloorPlan,
          rmats: dict[str, dict[str, str]]) -> None:
    length = s1 - s0
    for side, lab in ((-1, labels[0]), (1, labels[1])):
        if lab < 0:
            continue
        mat = rmats[plan.regions[lab].id]["wall"]
        off = at + side * WALL_T / 2
        if axis == 0:
            boxes.append(Box((off, (s0 + s1) / 2, WALL_HEIGHT / 2), (WALL_T, length, WALL_HEIGHT), mat, 0.0, 1.2))
        else:
            boxes.append(Box(((s0 + s1) / 2, off, WALL_HEIGHT / 2), (length, WALL_T, WALL_HEIGHT), mat, 0.0, 1.2))


def _free_grid(plan: FloorPlan, elements: list[Element], walls: list[Box]) -> np.ndarray:
    lab = plan.labels()
    occupied = lab < 0
    ny, nx = lab.shape
    for b in walls + [b for e in elements for b in e.boxes if b.center[2] - b.size[2] / 2 < 1.0]:
        poly = b.footprint()
        (x0, y0), (x1, y1) = poly.min(axis=0), poly.max(axis=0)
        r0, c0 = int(round(y0 / RES)), int(round(x0 / RES))
        r1, c1 = max(int(round(y1 / RES)), r0 + 1), max(int(round(x1 / RES)), c0 + 1)
        occupied[min(max(r0, 0), ny):min(max(r1, 0), ny), min(max(c0, 0), nx):min(max(c1, 0), nx)] = True
    r = int(math.ceil(ROBOT_RADIUS / RES))
    yy, xx = np.mgrid[-r:r + 1, -r:r + 1]
    return binary_erosion(~occupied, structure=(xx**2 + yy**2) <= r * r, border_value=0)


def _keep_connected(plan: FloorPlan, elements: list[Element], walls: list[Box]) -> list[Element]:
    """A safety net: while some region cannot be reached, leave out the largest movable object."""
    from topobench_sim.world.geodesic import GeodesicOracle

    centres = np.array([r.center for r in plan.regions])
    elements = list(elements)
    while True:
        oracle = GeodesicOracle(_free_grid(plan, elements, walls))
        if np.isfinite(oracle.distances(centres[:1], centres)).all():
            return elements
        movable = [e for e in elements if e.movable]
        if not movable:
            return elements
        area = [sum(b.size[0] * b.size[1] for b in e.boxes) for e in movable]
        elements.remove(movable[int(np.argmax(area))])


def build_world(recipe: SceneRecipe) -> World:
    """Build the world a recipe describes; the same recipe gives the same world."""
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
    _check_unmapped(plan, recipe)
    walls = _walls(plan, rmats)
    structure = list(walls)
    for r in plan.regions:
        m = rmats[r.id]
        cx, cy = r.center
        structure.append(Box((cx, cy, -0.025), (r.width, r.depth, 0.05), m["floor"], 0.0, 1.0))
        structure.append(Box((cx, cy, WALL_HEIGHT + 0.025), (r.width, r.depth, 0.05), m["ceiling"], 0.0, 2.0))
    flat = [e for r in plan.regions for e in elements[r.id]]
    flat = _keep_connected(plan, flat, walls)
    lights = tuple((r.center[0], r.center[1], WALL_HEIGHT - 0.2) for r in plan.regions)
    used = {b.material for b in structure} | {b.material for e in flat for b in e.boxes}
    used.add(_clutter_material(mats))
    return World(recipe, plan, {k: v for k, v in sorted(mats.specs.items()) if k in used}, rmats, tuple(structure),
                 tuple(flat), lights, _free_grid(plan, flat, walls))


def _clutter_material(mats: _Materials) -> str:
    name = "clutter"
    mats.specs[name] = TextureSpec("noise", 99, "mixed")
    return name


def clutter_material() -> str:
    """Material of the boxes a condition adds."""
    return "clutter"
