"""Furniture built from boxes, and its placement along a region's walls.

Items are made in local coordinates (x across the item, y its depth with the back at y = 0,
facing +y) and placed against a wall facing into the room.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from topobench_sim.world.geometry import Box
from topobench_sim.world.layouts import Region
from topobench_sim.world.pieces import Piece


@dataclass(frozen=True)
class Element:
    """One thing in the world that a twin can copy and a condition can move: boxes (the procedural
    style) and catalog models placed in the world (pieces)."""

    id: str
    region: str
    kind: str
    boxes: tuple[Box, ...]
    movable: bool = True
    pieces: tuple[Piece, ...] = ()

    def moved(self, dx: float, dy: float, dyaw: float = 0.0, pivot: tuple[float, float] | None = None,
              **changes) -> "Element":
        """The same element translated (and turned about `pivot`), with other fields changed."""
        fields = {"id": self.id, "region": self.region, "kind": self.kind, "movable": self.movable,
                  "boxes": tuple(b.moved(dx, dy, dyaw, pivot) for b in self.boxes),
                  "pieces": tuple(p.moved(dx, dy, dyaw, pivot) for p in self.pieces), **changes}
        return Element(**fields)

    @property
    def yaw(self) -> float:
        """The heading of the element's first part (the wall it stands against)."""
        return self.boxes[0].yaw if self.boxes else self.pieces[0].yaw if self.pieces else 0.0


def _b(cx: float, cy: float, cz: float, sx: float, sy: float, sz: float, mat: str, tile: float = 0.5) -> Box:
    return Box((cx, cy, cz), (sx, sy, sz), mat, 0.0, tile)


def desk(m: dict[str, str]) -> tuple[float, float, list[Box]]:
    w, d = 1.4, 0.7
    boxes = [_b(0, d / 2, 0.74, w, d, 0.04, m["wood"])]
    boxes += [_b(sx * (w / 2 - 0.05), d / 2 + sy * (d / 2 - 0.05), 0.36, 0.05, 0.05, 0.72, m["metal"])
              for sx in (-1, 1) for sy in (-1, 1)]
    boxes.append(_b(0.3, 0.2, 0.95, 0.5, 0.04, 0.35, m["screen"]))  # a monitor
    return w, d, boxes


def chair(m: dict[str, str]) -> tuple[float, float, list[Box]]:
    return 0.5, 0.5, [_b(0, 0.25, 0.45, 0.45, 0.45, 0.06, m["fabric"]), _b(0, 0.04, 0.75, 0.45, 0.06, 0.55, m["fabric"]),
                      _b(0, 0.25, 0.21, 0.06, 0.06, 0.42, m["metal"])]


def shelf(m: dict[str, str]) -> tuple[float, float, list[Box]]:
    w, d, h = 1.0, 0.35, 1.9
    boxes = [_b(0, 0.02, h / 2, w, 0.04, h, m["wood"])]
    boxes += [_b(sx * (w / 2 - 0.02), d / 2, h / 2, 0.04, d, h, m["wood"]) for sx in (-1, 1)]
    for i, z in enumerate((0.05, 0.5, 0.95, 1.4, 1.85)):
        boxes.append(_b(0, d / 2, z, w, d, 0.03, m["wood"]))
        if i < 4:  # books: a row of coloured blocks on each shelf
            boxes.append(_b(-0.15 + 0.1 * (i % 2), d / 2, z + 0.16, 0.6, 0.25, 0.28, m["books"], 0.3))
    return w, d, boxes


def cabinet(m: dict[str, str]) -> tuple[float, float, list[Box]]:
    return 0.8, 0.5, [_b(0, 0.25, 0.55, 0.8, 0.5, 1.1, m["paint"])]


def plant(m: dict[str, str]) -> tuple[float, float, list[Box]]:
    return 0.5, 0.5, [_b(0, 0.25, 0.2, 0.35, 0.35, 0.4, m["pot"]), _b(0, 0.25, 0.85, 0.5, 0.5, 0.9, m["leaves"], 0.3)]


def sofa(m: dict[str, str]) -> tuple[float, float, list[Box]]:
    return 2.0, 0.9, [_b(0, 0.45, 0.22, 2.0, 0.9, 0.44, m["fabric"]), _b(0, 0.1, 0.6, 2.0, 0.2, 0.5, m["fabric"]),
                      _b(-0.9, 0.45, 0.5, 0.2, 0.9, 0.3, m["fabric"]), _b(0.9, 0.45, 0.5, 0.2, 0.9, 0.3, m["fabric"])]


def bed(m: dict[str, str]) -> tuple[float, float, list[Box]]:
    return 1.5, 2.0, [_b(0, 1.0, 0.25, 1.5, 2.0, 0.5, m["fabric"]), _b(0, 0.05, 0.6, 1.5, 0.1, 1.2, m["wood"]),
                      _b(0, 0.3, 0.55, 1.2, 0.4, 0.12, m["paint"])]


def counter(m: dict[str, str]) -> tuple[float, float, list[Box]]:
    return 2.0, 0.6, [_b(0, 0.3, 0.45, 2.0, 0.6, 0.9, m["paint"]), _b(0, 0.3, 0.92, 2.0, 0.62, 0.04, m["stone"]),
                      _b(0, 0.03, 1.7, 2.0, 0.06, 0.6, m["paint"])]


def bench(m: dict[str, str]) -> tuple[float, float, list[Box]]:
    return 1.5, 0.45, [_b(0, 0.22, 0.45, 1.5, 0.45, 0.05, m["wood"]), _b(-0.65, 0.22, 0.22, 0.08, 0.4, 0.44, m["metal"]),
                       _b(0.65, 0.22, 0.22, 0.08, 0.4, 0.44, m["metal"])]


ITEMS: dict[str, Callable[[dict[str, str]], tuple[float, float, list[Box]]]] = {
    "desk": desk, "chair": chair, "shelf": shelf, "cabinet": cabinet, "plant": plant, "sofa": sofa, "bed": bed,
    "counter": counter, "bench": bench}
MENUS: dict[str, tuple[str, ...]] = {
    "office": ("desk", "shelf", "cabinet", "plant", "chair", "shelf", "desk"),
    "cubicle": ("desk", "chair", "cabinet", "plant", "shelf"),
    "corridor": ("plant", "bench", "cabinet"),
    "aisle": ("plant", "cabinet"),
    "hallway": ("plant", "cabinet", "bench"),
    "lobby": ("plant", "bench"),
    "living": ("sofa", "shelf", "plant", "cabinet", "desk"),
    "kitchen": ("counter", "cabinet", "plant", "desk"),
    "bedroom": ("bed", "cabinet", "shelf", "plant", "desk"),
    "bath": ("cabinet", "plant", "counter"),
}
MARGIN = 0.06  # wall lining thickness: furniture starts this far from the region edge


def _sides(region: Region) -> list[tuple[str, float]]:
    return [("N", region.width), ("S", region.width), ("E", region.depth), ("W", region.depth)]


def place_against_wall(region: Region, side: str, along: float, w: float, d: float) -> tuple[float, float, float]:
    """(x, y, yaw) of an item's back-centre against wall `side`, `along` metres from the side's start."""
    if side == "S":
        return region.x0 + along, region.y0 + MARGIN, 0.0
    if side == "N":
        return region.x1 - along, region.y1 - MARGIN, math.pi
    if side == "W":
        return region.x0 + MARGIN, region.y1 - along, -math.pi / 2
    return region.x1 - MARGIN, region.y0 + along, math.pi / 2


def transform(boxes: list[Box], x: float, y: float, yaw: float) -> tuple[Box, ...]:
    """Local item boxes → world boxes at (x, y) rotated by yaw."""
    c, s = math.cos(yaw), math.sin(yaw)
    out = []
    for b in boxes:
        lx, ly, lz = b.center
        out.append(Box((x + c * lx - s * ly, y + s * lx + c * ly, lz), b.size, b.material, b.yaw + yaw, b.tile))
    return tuple(out)


def _overlaps(poly: np.ndarray, rects: list[tuple[float, float, float, float]]) -> bool:
    x0, y0 = poly.min(axis=0)
    x1, y1 = poly.max(axis=0)
    return any(x0 < r[2] and r[0] < x1 and y0 < r[3] and r[1] < y1 for r in rects)


def partitions(region: Region, sides: str, material: str) -> Element:
    """Low cubicle walls (1.3 m) along the given sides of a region."""
    boxes = []
    h, t = 1.3, 0.06
    for side in sides:
        if side in "NS":
            y = region.y1 - t / 2 if side == "N" else region.y0 + t / 2
            boxes.append(Box((region.center[0], y, h / 2), (region.width, t, h), material, 0.0, 0.6))
        else:
            x = region.x1 - t / 2 if side == "E" else region.x0 + t / 2
            boxes.append(Box((x, region.center[1], h / 2), (t, region.depth, h), material, 0.0, 0.6))
    return Element(f"{region.id}/partitions", region.id, "partitions", tuple(boxes), movable=False)


def furnish(region: Region, materials: dict[str, str], density: float, keep_clear: list[tuple[float, float, float, float]],
            rng: np.random.Generator, sides: str = "NSEW") -> list[Element]:
    """Items from the region kind's menu, each against one of `sides` (the region's walls),
    never in a door's clearance or on another item."""
    menu = MENUS.get(region.kind, ("cabinet", "plant"))
    area = region.width * region.depth
    n_items = int(round(density * min(len(menu), max(1, area / 3.0))))
    # Keep the middle of every region walkable: a 1.2 m free core.
    cx, cy = region.center
    taken = list(keep_clear) + [(cx - 0.6, cy - 0.6, cx + 0.6, cy + 0.6)]
    elements = []
    for i in range(n_items):
        kind = menu[i % len(menu)]
        w, d, local = ITEMS[kind](materials)
        for _ in range(25):
            options = [sl for sl in _sides(region) if sl[0] in sides]
            if not options:
                break
            side, length = options[int(rng.integers(len(options)))]
            if length < w + 0.3:
                continue
            along = float(rng.uniform(w / 2 + 0.1, length - w / 2 - 0.1))
            x, y, yaw = place_against_wall(region, side, along, w, d)
            boxes = transform(local, x, y, yaw)
            poly = np.concatenate([b.footprint() for b in boxes])
            if _overlaps(poly, taken) or poly[:, 0].min() < region.x0 or poly[:, 0].max() > region.x1 \
                    or poly[:, 1].min() < region.y0 or poly[:, 1].max() > region.y1:
                continue
            taken.append((*poly.min(axis=0), *poly.max(axis=0)))
            elements.append(Element(f"{region.id}/{kind}-{i}", region.id, kind, boxes))
            break
    return elements


def poster(region: Region, side: str, along: float, material: str, idx: int) -> Element:
    """A picture on a wall at eye height: the most distinctive thing in a room."""
    x, y, yaw = place_against_wall(region, side, along, 0.8, 0.02)
    box = transform([Box((0.0, 0.015, 1.55), (0.8, 0.02, 0.6), material, 0.0, 0.8)], x, y, yaw)
    return Element(f"{region.id}/poster-{idx}", region.id, "poster", box, movable=False)
