"""Floor-plan generators: regions (rectangles), the doors between them, and a label grid.

Every generator returns a FloorPlan; walls are derived from it, never drawn by hand, so a
new layout is one function here. Regions in the same `group` are open to each other (no wall).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

RES = 0.1  # metres per label-grid cell
WALL_HEIGHT = 2.6


@dataclass(frozen=True)
class Region:
    """A named rectangle of the floor plan. `door_side` is the wall (N/S/E/W) its main door is in."""

    id: str
    kind: str
    x0: float
    y0: float
    x1: float
    y1: float
    group: str = ""
    door_side: str = ""

    @property
    def center(self) -> tuple[float, float]:  # noqa: D102
        return ((self.x0 + self.x1) / 2, (self.y0 + self.y1) / 2)

    @property
    def width(self) -> float:  # noqa: D102
        return self.x1 - self.x0

    @property
    def depth(self) -> float:  # noqa: D102
        return self.y1 - self.y0


@dataclass(frozen=True)
class Door:
    """An opening: a rectangle straddling a wall line, where no wall is built."""

    x0: float
    y0: float
    x1: float
    y1: float


@dataclass(frozen=True)
class FloorPlan:
    """Regions and doors in a size[0] × size[1] metre plan."""

    size: tuple[float, float]
    regions: tuple[Region, ...]
    doors: tuple[Door, ...]

    def region(self, rid: str) -> Region:
        """Region by id."""
        for r in self.regions:
            if r.id == rid:
                return r
        raise KeyError(rid)

    def labels(self) -> np.ndarray:
        """Region index of every RES-sized cell (row = y, column = x), −1 outside every region."""
        nx, ny = int(round(self.size[0] / RES)), int(round(self.size[1] / RES))
        lab = np.full((ny, nx), -1, np.int32)
        for i, r in enumerate(self.regions):
            lab[int(round(r.y0 / RES)):int(round(r.y1 / RES)), int(round(r.x0 / RES)):int(round(r.x1 / RES))] = i
        return lab


def corridor_layout(size: tuple[float, float], rooms: int, rng: np.random.Generator) -> FloorPlan:
    """A straight corridor along x with equal rooms on both sides, one door each: repeated structure."""
    sx, sy = size
    cw = 2.4
    y0, y1 = round((sy - cw) / 2, 1), round((sy + cw) / 2, 1)
    per_side = max(1, rooms // 2)
    room_w = round(sx / per_side, 1)
    regions, doors = [], []
    for k in range(per_side):
        x0, x1 = round(k * room_w, 1), round(min(sx, (k + 1) * room_w), 1)
        regions.append(Region(f"corridor-{k}", "corridor", x0, y0, x1, y1, group="corridor"))
        mid = round((x0 + x1) / 2, 1)
        regions.append(Region(f"room-{2 * k}", "office", x0, y1, x1, sy, door_side="S"))
        doors.append(Door(mid - 0.6, y1 - 0.2, mid + 0.6, y1 + 0.2))
        regions.append(Region(f"room-{2 * k + 1}", "office", x0, 0.0, x1, y0, door_side="N"))
        doors.append(Door(mid - 0.6, y0 - 0.2, mid + 0.6, y0 + 0.2))
    return FloorPlan((sx, sy), tuple(regions), tuple(doors))


def office_layout(size: tuple[float, float], rooms: int, rng: np.random.Generator) -> FloorPlan:
    """An open-plan office: rows of 3 m cubicles facing aisles, joined by a cross aisle at the east end."""
    sx, sy = size
    cub, aisle, cross = 3.0, 1.8, 1.8
    n_cols = max(1, int((sx - cross) // cub))
    width = n_cols * cub  # equal cubicles; what is left widens the cross aisle
    regions: list[Region] = []

    def cubicle_row(row: int, y: float, facing: str) -> None:
        for c in range(n_cols):
            x0, x1 = round(c * cub, 1), round((c + 1) * cub, 1)
            regions.append(Region(f"cubicle-{row}-{c}", "cubicle", x0, round(y, 1), x1, round(y + cub, 1),
                                  group="hall", door_side=facing))

    y, row, n_aisles = 0.0, 0, 0
    while y + cub + aisle <= sy + 1e-6:
        cubicle_row(row, y, "N")
        y += cub
        row += 1
        top = sy if y + aisle + cub > sy + 1e-6 else y + aisle
        regions.append(Region(f"aisle-{n_aisles}", "aisle", 0.0, round(y, 1), round(width, 1), round(top, 1), group="hall"))
        n_aisles += 1
        y = top
        if y + cub <= sy + 1e-6:
            cubicle_row(row, y, "S")
            y += cub
            row += 1
    if y < sy - 1.2:  # a strip too narrow to walk is left solid
        regions.append(Region(f"aisle-{n_aisles}", "aisle", 0.0, round(y, 1), round(width, 1), sy, group="hall"))
    regions.append(Region("aisle-cross", "aisle", round(width, 1), 0.0, sx, sy, group="hall"))
    return FloorPlan((sx, sy), tuple(regions), ())


FLAT_WIDTH = 18.0  # metres of an apartment layout per flat


def _flat(x_off: float, sx: float, sy: float, rooms: int, prefix: str) -> tuple[list[Region], list[Door]]:
    """One flat `sx` wide starting at `x_off`: its hallway, living room and kitchen on the north side,
    bedrooms and a bath on the south side, each with one door onto the hallway."""
    hw = 1.6
    y0, y1 = round((sy - hw) / 2, 1), round((sy + hw) / 2, 1)
    regions = [Region(f"{prefix}hall", "hallway", round(x_off, 1), y0, round(x_off + sx, 1), y1, group="hall")]
    doors = []

    def room(name: str, kind: str, x0: float, x1: float, north: bool) -> None:
        x0, x1 = round(x0, 1), round(x1, 1)
        if north:
            regions.append(Region(f"{prefix}{name}", kind, x0, y1, x1, sy, door_side="S"))
            yd = y1
        else:
            regions.append(Region(f"{prefix}{name}", kind, x0, 0.0, x1, y0, door_side="N"))
            yd = y0
        mid = round((x0 + x1) / 2, 1)
        half = 0.6 if north else 0.55
        doors.append(Door(mid - half, yd - 0.2, mid + half, yd + 0.2))

    split = x_off + 0.6 * sx
    room("living", "living", x_off, split, True)
    room("kitchen", "kitchen", split, x_off + sx, True)
    n_bed = max(2, rooms - 3)
    bath_w = 2.4
    bed_w = round((sx - bath_w) / n_bed, 1)
    x = x_off
    for i in range(n_bed):
        room(f"bedroom-{i}", "bedroom", x, x + bed_w, False)
        x = round(x + bed_w, 1)
    room("bath", "bath", x, x_off + sx, False)
    return regions, doors


def apartment_layout(size: tuple[float, float], rooms: int, rng: np.random.Generator) -> FloorPlan:
    """Flats side by side along one hallway, one per FLAT_WIDTH metres (at least one): in each, a
    living room and kitchen on one side and `rooms − 3` equal bedrooms and a bath on the other. The
    first flat's regions are `hall`, `living`, `kitchen`, `bedroom-i`, `bath`; flat k's are prefixed
    `flat{k}-`, so a second flat is an unmapped wing for novel test sequences."""
    sx, sy = size
    flats = max(1, int(round(sx / FLAT_WIDTH)))
    width = sx / flats
    regions: list[Region] = []
    doors: list[Door] = []
    for k in range(flats):
        r, d = _flat(k * width, width, sy, rooms, f"flat{k}-" if k else "")
        regions += r
        doors += d
    return FloorPlan((sx, sy), tuple(regions), tuple(doors))


LAYOUT_GENERATORS: dict[str, Callable[[tuple[float, float], int, np.random.Generator], FloorPlan]] = {
    "corridor": corridor_layout, "office": office_layout, "apartment": apartment_layout}
