"""Rooms furnished from the asset catalogs: every model at its catalog size, against walls or
free-standing, never overlapping, never in a doorway, a window or the walkable core of a room;
and the building's fixtures — a door in every doorway, windows in outer walls, ceiling lights.

What a room holds is its kind's programme (PROGRAMMES) filled from the building's finish schedule
(world/finish.py): the same chair, desk and locker models everywhere, accents drawn per room."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from topobench_sim.world.finish import ROLES, Finish
from topobench_sim.world.furniture import MARGIN, Element, place_against_wall
from topobench_sim.world.layouts import WALL_HEIGHT, FloorPlan, Region
from topobench_sim.world.pieces import Piece

CORE = 0.45  # half-size of the free square kept around a region's centre (routes run through it)
PATH = 0.65  # half-width of the free strip from each door to the centre
WINDOW_EVERY = 2.8  # metres of outer wall per window
SILL = 0.3  # depth in front of a window kept clear at its height (the frame, the sill, the glass seen)
Rect = tuple[float, float, float, float]


@dataclass(frozen=True)
class Opening:
    """A window's hole in the wall on `side` of `region`: its span along the wall (world x for N/S
    walls, y for E/W) and its bottom and top heights."""

    region: str
    side: str
    lo: float
    hi: float
    bottom: float
    top: float


@dataclass
class Room:
    """One region being furnished: its walls, doors and windows, and what is taken on its floor
    and on its walls."""

    region: Region
    walls: str
    doors: list[tuple[str, float, float]]
    windows: list[Opening] = field(default_factory=list)
    taken: list[Rect] = field(default_factory=list)
    on_walls: list[tuple[str, float, float, float, float]] = field(default_factory=list)
    elements: list[Element] = field(default_factory=list)

    def free(self, poly: np.ndarray) -> bool:
        """Whether a footprint lies inside the room and clear of everything taken."""
        r = self.region
        (x0, y0), (x1, y1) = poly.min(axis=0), poly.max(axis=0)
        if x0 < r.x0 - 1e-6 or x1 > r.x1 + 1e-6 or y0 < r.y0 - 1e-6 or y1 > r.y1 + 1e-6:
            return False
        return not any(x0 < t[2] and t[0] < x1 and y0 < t[3] and t[1] < y1 for t in self.taken)

    def meets_window(self, poly: np.ndarray, z0: float, z1: float) -> bool:
        """Whether a box (footprint, heights z0–z1) reaches into the space in front of a window on
        any wall — the one it stands against or, near a corner, the next."""
        r = self.region
        (x0, y0), (x1, y1) = poly.min(axis=0), poly.max(axis=0)
        for o in self.windows:
            if not (z0 < o.top and o.bottom < z1):
                continue
            zone = {"S": (o.lo, r.y0 - 1.0, o.hi, r.y0 + SILL), "N": (o.lo, r.y1 - SILL, o.hi, r.y1 + 1.0),
                    "W": (r.x0 - 1.0, o.lo, r.x0 + SILL, o.hi), "E": (r.x1 - SILL, o.lo, r.x1 + 1.0, o.hi)}[o.side]
            if x0 < zone[2] and zone[0] < x1 and y0 < zone[3] and zone[1] < y1:
                return True
        return False

    def take(self, poly: np.ndarray) -> None:
        """Mark a footprint's bounding rectangle as taken."""
        (x0, y0), (x1, y1) = poly.min(axis=0), poly.max(axis=0)
        self.taken.append((float(x0), float(y0), float(x1), float(y1)))

    def wall_busy(self, side: str, lo: float, hi: float, z0: float, z1: float, doors_pad: float = 0.15) -> bool:
        """Whether a span of a wall (world coordinates along it, heights z0–z1) meets a doorway, a
        window or something already hung there."""
        if any(s == side and lo < b + doors_pad and a - doors_pad < hi for s, a, b in self.doors):
            return True
        if any(o.side == side and lo < o.hi and o.lo < hi and z0 < o.top and o.bottom < z1 for o in self.windows):
            return True
        return any(s == side and lo < b and a < hi and z0 < t and bt < z1 for s, a, b, bt, t in self.on_walls)


def side_length(r: Region, side: str) -> float:
    """Length of a region's side."""
    return r.width if side in "NS" else r.depth


def along_to_world(r: Region, side: str, along: float) -> float:
    """World coordinate (x on N/S sides, y on E/W) of a point `along` metres from the side's start
    (the start place_against_wall counts from)."""
    return {"S": r.x0 + along, "N": r.x1 - along, "W": r.y1 - along, "E": r.y0 + along}[side]


def inward(yaw: float) -> np.ndarray:
    """The direction an item placed with `yaw` faces (its local +y)."""
    return np.array([-math.sin(yaw), math.cos(yaw)])


def door_spans(plan: FloorPlan, r: Region) -> list[tuple[str, float, float]]:
    """The doors in a region's sides: (side, lo, hi), the span in world coordinates along it."""
    out = []
    for d in plan.doors:
        mx, my = (d.x0 + d.x1) / 2, (d.y0 + d.y1) / 2
        for side, on in (("S", abs(my - r.y0) < 0.25), ("N", abs(my - r.y1) < 0.25),
                         ("W", abs(mx - r.x0) < 0.25), ("E", abs(mx - r.x1) < 0.25)):
            lo, hi = (d.x0, d.x1) if side in "NS" else (d.y0, d.y1)
            a, b = (r.x0, r.x1) if side in "NS" else (r.y0, r.y1)
            if on and hi > a and lo < b:
                out.append((side, lo, hi))
    return out


def clear_zones(r: Region, doors: list[tuple[str, float, float]], strip: float = 0.0) -> list[Rect]:
    """Floor kept free: the core around the centre (routes run through it), or in a corridor
    (`strip` > 0) a band of that half-width along its axis; and, from every door, a strip to the
    centre and the swing of the door leaf."""
    cx, cy = r.center
    if strip and r.width >= r.depth:
        zones = [(r.x0, cy - strip, r.x1, cy + strip)]
    elif strip:
        zones = [(cx - strip, r.y0, cx + strip, r.y1)]
    else:
        zones = [(cx - CORE, cy - CORE, cx + CORE, cy + CORE)]
    for side, lo, hi in doors:
        mid = (lo + hi) / 2
        if side in "NS":
            yw = r.y0 if side == "S" else r.y1
            zones.append((min(mid, cx) - PATH, min(yw, cy), max(mid, cx) + PATH, max(yw, cy)))
            zones.append((lo - 0.4, yw - 1.0, hi + 0.4, yw + 1.0))
        else:
            xw = r.x0 if side == "W" else r.x1
            zones.append((min(xw, cx), min(mid, cy) - PATH, max(xw, cx), max(mid, cy) + PATH))
            zones.append((xw - 1.0, lo - 0.4, xw + 1.0, hi + 0.4))
    return zones


class Furnisher:
    """Places catalog models in one room, each placement checked against what is taken."""

    def __init__(self, room: Room, assets, finish: Finish, rng: np.random.Generator, density: float) -> None:
        self.room, self.assets, self.finish, self.rng, self.density = room, assets, finish, rng, density
        self.count = 0

    def key(self, role: str) -> str:
        """The model of a role: the building's own for shared roles, a fresh draw for the others."""
        if role in self.finish.models:
            return self.finish.models[role]
        options = ROLES[role]
        return options[int(self.rng.integers(len(options)))]

    def size(self, key: str) -> tuple[float, float, float]:
        """A model's catalog size (w, d, h) in metres."""
        m = self.assets.model(key)
        return (m.width, m.depth, m.height)

    def chance(self, p: float) -> bool:
        """A draw that comes true with probability p scaled by the recipe's furniture density."""
        return bool(self.rng.random() < min(1.0, p * self.density / 0.7))

    def add(self, role: str, pieces: list[Piece], movable: bool = True) -> Element:
        """Record pieces as one element of the room (what twins copy and conditions move)."""
        self.count += 1
        e = Element(f"{self.room.region.id}/{role}-{self.count}", self.room.region.id, role, (), movable, tuple(pieces))
        self.room.elements.append(e)
        return e

    def at_wall(self, key: str, side: str, along: float, *, offset: float = 0.0, z: float | None = None,
                materials: tuple = (), check: bool = True) -> Piece | None:
        """A model with its back to wall `side`, `along` metres from the side's start and `offset`
        metres out from it; None if it meets a doorway, a window or something taken."""
        r = self.room.region
        w, d, h = self.size(key)
        z = self.assets.model(key).elevation if z is None else z
        length = side_length(r, side)
        if along - w / 2 < 0.02 or along + w / 2 > length - 0.02 or side not in self.room.walls:
            return None
        wc = along_to_world(r, side, along)
        if check and self.room.wall_busy(side, wc - w / 2, wc + w / 2, z, z + h if z < 1.0 else z + h):
            return None
        x, y, yaw = place_against_wall(r, side, along, w, d)
        n = inward(yaw)
        piece = Piece(key, x + offset * n[0], y + offset * n[1], z, yaw, (w, d, h), materials)
        poly = piece.footprint()
        if check and (z < 1.0 and not self.room.free(poly) or self.room.meets_window(poly, z, z + h)):
            return None
        return piece

    def clear(self, piece: Piece) -> bool:
        """Whether a piece standing on another (a computer on a desk) keeps out of the windows."""
        return not self.room.meets_window(piece.footprint(), piece.z, piece.top)

    def commit(self, piece: Piece, side: str | None = None) -> Piece:
        """Take a placed piece's floor (below 1 m) or wall span (above)."""
        if piece.z < 1.0:
            self.room.take(piece.footprint())
        if side is not None:
            poly = piece.footprint()
            axis = 0 if side in "NS" else 1
            self.room.on_walls.append((side, float(poly[:, axis].min()), float(poly[:, axis].max()), piece.z, piece.top))
        return piece

    def along_wall(self, role: str, sides: str | None = None, key: str | None = None, tries: int = 30,
                   **kw) -> Piece | None:
        """One model against a random free spot of a wall (of `sides`), or None."""
        key = key or self.key(role)
        w = self.size(key)[0]
        sides = [s for s in (sides or self.room.walls) if s in self.room.walls]
        for _ in range(tries if sides else 0):
            side = sides[int(self.rng.integers(len(sides)))]
            length = side_length(self.room.region, side)
            if length < w + 0.1:
                continue
            piece = self.at_wall(key, side, float(self.rng.uniform(w / 2 + 0.03, length - w / 2 - 0.03)), **kw)
            if piece is not None:
                return self.commit(piece, side)
        return None

    def placed(self, role: str, sides: str | None = None, **kw) -> Element | None:
        """`along_wall`, recorded as an element."""
        piece = self.along_wall(role, sides, **kw)
        return self.add(role, [piece]) if piece is not None else None

    def free_standing(self, key: str, x: float, y: float, yaw: float, materials: tuple = ()) -> Piece | None:
        """A model with its back-centre at (x, y), or None where its footprint is not free."""
        w, d, h = self.size(key)
        piece = Piece(key, x, y, self.assets.model(key).elevation, yaw, (w, d, h), materials)
        poly = piece.footprint()
        return piece if self.room.free(poly) and not self.room.meets_window(poly, piece.z, piece.top) else None


Programme = Callable[[Furnisher], None]
