"""What every world is built on, whatever furnishes it: walls derived from the floor plan (with
window openings and skirting where a building has them), the recipe checks shared by both styles,
the walkable grid and the connectivity safety net."""

from __future__ import annotations

import fnmatch
import math
from typing import Callable

import numpy as np
from scipy.ndimage import binary_erosion

from topobench_sim.errors import InputError
from topobench_sim.world.core import SOLID_KINDS
from topobench_sim.world.furniture import Element
from topobench_sim.world.geometry import Box
from topobench_sim.world.layouts import RES, WALL_HEIGHT, FloorPlan
from topobench_sim.world.record import ROBOT_RADIUS
from topobench_sim.world.recipe import SceneRecipe
from topobench_sim.world.twins import suite_transforms, twin_transform  # noqa: F401  (where the builds find them)

WALL_T = 0.05


def beyond(plan: FloorPlan, index: int) -> dict[str, np.ndarray]:
    """The region labels of the grid cells just outside each side (N, S, E, W) of a region; −1
    where that is outside the plan."""
    r = plan.regions[index]
    lab = np.pad(plan.labels(), 1, constant_values=-1)
    y0, y1 = int(round(r.y0 / RES)) + 1, int(round(r.y1 / RES)) + 1
    x0, x1 = int(round(r.x0 / RES)) + 1, int(round(r.x1 / RES)) + 1
    return {"N": lab[y1, x0:x1], "S": lab[y0 - 1, x0:x1], "E": lab[y0:y1, x1], "W": lab[y0:y1, x0 - 1]}


def wall_sides(plan: FloorPlan, index: int) -> str:
    """The sides of a region that are walls: on the plan's edge or next to a region of another group."""
    r = plan.regions[index]
    out = ""
    for side, cells in beyond(plan, index).items():
        neighbours = [c for c in cells if c >= 0 and (not r.group or plan.regions[c].group != r.group)]
        if (cells < 0).all() or len(neighbours) == len(cells):
            out += side
    return out


def check_unmapped(plan: FloorPlan, recipe: SceneRecipe) -> None:
    ids = [r.id for r in plan.regions]
    for p in recipe.unmapped:
        if not fnmatch.filter(ids, p):
            raise InputError(recipe.name, f"field 'unmapped': {p!r} names no region", f"regions are {', '.join(ids)}")
    if all(any(fnmatch.fnmatchcase(i, p) for p in recipe.unmapped) for i in ids):
        raise InputError(recipe.name, "field 'unmapped': every region is unmapped", "leave a part of the world to map")


def walls(plan: FloorPlan, rmats: dict[str, dict[str, str]], openings=(), skirting: str | None = None,
          tile: Callable[[str], float] = lambda m: 1.2) -> list[Box]:
    """The walls of a plan: every boundary between regions of different groups and every outer edge,
    except doors; one box per side, in the material that side of its region has (`wall-N`… else
    `wall`), cut around window `openings` (objects with region, side, lo, hi, bottom, top), with a
    `skirting` board at its foot when a material is given."""
    lab = np.pad(plan.labels(), 1, constant_values=-1)
    groups = [r.group for r in plan.regions]

    def open_between(a: int, b: int, x: float, y: float) -> bool:
        if a < 0 or b < 0:
            return False
        if groups[a] and groups[a] == groups[b]:
            return True
        return any(d.x0 <= x <= d.x1 and d.y0 <= y <= d.y1 for d in plan.doors)

    holes: dict[tuple[str, str], list] = {}
    for o in openings:
        holes.setdefault((o.region, o.side), []).append(o)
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
                        _emit(boxes, axis, line * RES, (run_start - 1) * RES, (cell - 1) * RES, key, plan, rmats,
                              holes, skirting, tile)
                    run_start, key = cell, k
    return boxes


def _spans(s0: float, s1: float, holes: list) -> list[tuple[float, float, float, float]]:
    """(lo, hi, bottom, top) pieces of a wall from s0 to s1 with window holes cut out."""
    out, at = [], s0
    for o in sorted((o for o in holes if o.lo < s1 and o.hi > s0), key=lambda o: o.lo):
        lo, hi = max(o.lo, s0), min(o.hi, s1)
        if lo > at:
            out.append((at, lo, 0.0, WALL_HEIGHT))
        out += [(lo, hi, 0.0, o.bottom), (lo, hi, o.top, WALL_HEIGHT)]
        at = hi
    if at < s1:
        out.append((at, s1, 0.0, WALL_HEIGHT))
    return [s for s in out if s[1] - s[0] > 1e-6 and s[3] - s[2] > 1e-6]


def _emit(boxes: list[Box], axis: int, at: float, s0: float, s1: float, labels: tuple[int, int], plan: FloorPlan,
          rmats: dict[str, dict[str, str]], holes: dict, skirting: str | None, tile: Callable[[str], float]) -> None:
    for sgn, lab in ((-1, labels[0]), (1, labels[1])):
        if lab < 0:
            continue
        rid = plan.regions[lab].id
        side = ("E" if sgn < 0 else "W") if axis == 0 else ("N" if sgn < 0 else "S")  # the wall's side of its region
        mat = rmats[rid].get(f"wall-{side}", rmats[rid]["wall"])
        off = at + sgn * WALL_T / 2
        for lo, hi, z0, z1 in _spans(s0, s1, holes.get((rid, side), [])):
            mid, size = ((lo + hi) / 2, (z0 + z1) / 2), (hi - lo, z1 - z0)
            if axis == 0:
                boxes.append(Box((off, mid[0], mid[1]), (WALL_T, size[0], size[1]), mat, 0.0, tile(mat)))
            else:
                boxes.append(Box((mid[0], off, mid[1]), (size[0], WALL_T, size[1]), mat, 0.0, tile(mat)))
        if skirting is not None:
            k = at + sgn * (WALL_T + 0.006)
            centre = (k, (s0 + s1) / 2, 0.04) if axis == 0 else ((s0 + s1) / 2, k, 0.04)
            size3 = (0.012, s1 - s0, 0.08) if axis == 0 else (s1 - s0, 0.012, 0.08)
            boxes.append(Box(centre, size3, skirting, 0.0, 1.0))


def slabs(plan: FloorPlan, rmats: dict[str, dict[str, str]], tiles: dict[str, float] | Callable[[str], float]) -> list[Box]:
    """Floor and ceiling of every region, in its materials (`tiles`: metres per texture repeat, by
    slot, or a function of the material)."""
    tile = tiles if callable(tiles) else None
    out = []
    for r in plan.regions:
        m = rmats[r.id]
        cx, cy = r.center
        for slot, z in (("floor", -0.025), ("ceiling", WALL_HEIGHT + 0.025)):
            out.append(Box((cx, cy, z), (r.width, r.depth, 0.05), m[slot], 0.0, tile(m[slot]) if tile else tiles[slot]))
    return out


Occupancy = Callable[[list[Element], tuple[int, int]], np.ndarray]


def free_grid(plan: FloorPlan, elements: list[Element], walls: list[Box], pieces: Occupancy | None = None) -> np.ndarray:
    """The walkable grid: region cells clear of walls and of everything below 1 m (boxes by their
    footprint, catalog models by `pieces`, which marks their cells), eroded by the robot's radius."""
    lab = plan.labels()
    occupied = lab < 0
    solid = [i for i, r in enumerate(plan.regions) if r.kind in SOLID_KINDS]  # a core's stair: no route enters
    if solid:
        occupied |= np.isin(lab, solid)
    ny, nx = lab.shape
    for b in walls + [b for e in elements for b in e.boxes if b.center[2] - b.size[2] / 2 < 1.0]:
        poly = b.footprint()
        (x0, y0), (x1, y1) = poly.min(axis=0), poly.max(axis=0)
        r0, c0 = int(round(y0 / RES)), int(round(x0 / RES))
        r1, c1 = max(int(round(y1 / RES)), r0 + 1), max(int(round(x1 / RES)), c0 + 1)
        occupied[min(max(r0, 0), ny):min(max(r1, 0), ny), min(max(c0, 0), nx):min(max(c1, 0), nx)] = True
    if pieces is not None:
        occupied |= pieces(elements, (ny, nx))
    r = int(math.ceil(ROBOT_RADIUS / RES))
    yy, xx = np.mgrid[-r:r + 1, -r:r + 1]
    return binary_erosion(~occupied, structure=(xx**2 + yy**2) <= r * r, border_value=0)


def _area(e: Element) -> float:
    return sum(b.size[0] * b.size[1] for b in e.boxes) + sum(p.size[0] * p.size[1] for p in e.pieces)


def keep_connected(plan: FloorPlan, elements: list[Element], walls: list[Box],
                   pieces: Occupancy | None = None) -> tuple[list[Element], np.ndarray]:
    """A safety net: while some region (but a solid one, a core's stair) cannot be reached, leave out
    the largest movable object.
    Returns the elements kept and their walkable grid."""
    from topobench_sim.world.geodesic import GeodesicOracle

    centres = np.array([r.center for r in plan.regions if r.kind not in SOLID_KINDS])
    elements = list(elements)
    while True:
        free = free_grid(plan, elements, walls, pieces)
        if np.isfinite(GeodesicOracle(free).distances(centres[:1], centres)).all():
            return elements, free
        movable = [e for e in elements if e.movable]
        if not movable:
            return elements, free
        elements.remove(max(movable, key=_area))
