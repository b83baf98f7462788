"""What each kind of room holds: a programme per region kind, filled with catalog models by a
Furnisher (world/furnish.py). Sets that belong together (a desk and its chair, a table and its
chairs, a sofa and its coffee table, a bed and its bedside tables) are placed and moved as one."""

from __future__ import annotations

import math

import numpy as np

from topobench_sim.world.furnish import Furnisher, inward, side_length
from topobench_sim.world.pieces import Piece

METAL = (("*", "metal"),)


def _spots(f: Furnisher, sides: str | None, width: float, tries: int = 80):
    """Random (side, along) positions on the room's walls (of `sides`) where `width` fits."""
    sides = [s for s in (sides or f.room.walls) if s in f.room.walls]
    for _ in range(tries if sides else 0):
        side = sides[int(f.rng.integers(len(sides)))]
        length = side_length(f.room.region, side)
        if length >= width + 0.1:
            yield side, float(f.rng.uniform(width / 2 + 0.03, length - width / 2 - 0.03))


def _facing(key: str, f: Furnisher, anchor: Piece, distance: float, along: float = 0.0) -> Piece:
    """A model whose back is `distance` out from `anchor`'s back along its facing direction (and
    `along` to its side), turned to face `anchor`."""
    w, d, h = f.size(key)
    n = inward(anchor.yaw)
    t = np.array([math.cos(anchor.yaw), math.sin(anchor.yaw)])
    x, y = np.array([anchor.x, anchor.y]) + n * distance + t * along
    return Piece(key, float(x), float(y), f.assets.model(key).elevation, anchor.yaw + math.pi, (w, d, h))


def _on_top(key: str, f: Furnisher, base: Piece, shift: float = 0.0) -> Piece:
    """A small model standing on `base` (a desk, a cabinet), near its back."""
    w, d, h = f.size(key)
    n = inward(base.yaw)
    t = np.array([math.cos(base.yaw), math.sin(base.yaw)])
    x, y = np.array([base.x, base.y]) + n * 0.05 + t * shift
    return Piece(key, float(x), float(y), base.top, base.yaw, (w, d, h))


def desk_set(f: Furnisher, sides: str | None = None, computer: float = 0.8) -> bool:
    """A desk against a wall, its office chair tucked in facing it, often a computer on it."""
    desk, chair = f.key("desk"), f.key("office-chair")
    dw, dd, _ = f.size(desk)
    cd = f.size(chair)[1]
    for side, along in _spots(f, sides, dw):
        p = f.at_wall(desk, side, along)
        if p is None:
            continue
        c = _facing(chair, f, p, dd - 0.25 + cd, float(f.rng.uniform(-0.15, 0.15)))
        if not f.room.free(c.footprint()):
            continue
        pieces = [f.commit(p, side), f.commit(c)]
        if f.rng.random() < computer:
            pc = _on_top(f.key("computer"), f, p, float(f.rng.uniform(-0.25, 0.25)) * dw)
            if f.clear(pc):
                pieces.append(pc)
        f.add("desk", pieces)
        return True
    return False


def table_set(f: Furnisher, chairs: int = 4) -> bool:
    """A free-standing table with chairs on its long sides, somewhere off the room's core."""
    r = f.room.region
    table, chair = f.key("dining-table"), f.key("dining-chair")
    tw, td, _ = f.size(table)
    cw, cd, _ = f.size(chair)
    for _ in range(40):
        yaw = 0.0 if r.width >= r.depth else math.pi / 2
        cx, cy = f.rng.uniform(r.x0 + 1.0, r.x1 - 1.0), f.rng.uniform(r.y0 + 1.0, r.y1 - 1.0)
        n, t = inward(yaw), np.array([math.cos(yaw), math.sin(yaw)])
        back = np.array([cx, cy]) - n * td / 2
        p = f.free_standing(table, float(back[0]), float(back[1]), yaw)
        if p is None:
            continue
        seats = []
        per_side = max(1, min(chairs // 2, int(tw // (cw + 0.1))))
        for k in range(per_side):
            off = (k - (per_side - 1) / 2) * (cw + 0.1)
            for sgn in (-1, 1):  # behind and in front of the table, facing it
                pos = np.array([cx, cy]) + n * sgn * (td / 2 + cd - 0.15) + t * off
                seats.append(Piece(chair, float(pos[0]), float(pos[1]), 0.0, yaw + (math.pi if sgn > 0 else 0.0),
                                   f.size(chair)))
        if all(f.room.free(s.footprint()) for s in seats):
            f.add("dining-table", [f.commit(p)] + [f.commit(s) for s in seats])
            return True
    return False


def sofa_set(f: Furnisher) -> bool:
    """A sofa against a wall, a coffee table in front of it, a TV unit on the opposite wall."""
    sofa, table = f.key("sofa"), f.key("coffee-table")
    sw, sd, _ = f.size(sofa)
    for side, along in _spots(f, None, sw):
        p = f.at_wall(sofa, side, along)
        if p is None:
            continue
        ct = _facing(table, f, p, sd + 0.45 + f.size(table)[1], 0.0)
        if not f.room.free(ct.footprint()):
            continue
        pieces = [f.commit(p, side), f.commit(ct)]
        opposite = {"N": "S", "S": "N", "E": "W", "W": "E"}[side]
        tv = f.key("tv-unit")
        t = f.at_wall(tv, opposite, side_length(f.room.region, side) - along)
        if t is not None:
            pieces.append(f.commit(t, opposite))
        f.add("sofa", pieces)
        return True
    return False


def bed_set(f: Furnisher) -> bool:
    """A bed with its head against a wall and a bedside table on each side that fits."""
    bed, side_table = f.key("bed"), f.key("bedside")
    bw, _, _ = f.size(bed)
    sw = f.size(side_table)[0]
    for side, along in _spots(f, None, bw):
        p = f.at_wall(bed, side, along)
        if p is None:
            continue
        pieces = [f.commit(p, side)]
        for sgn in (-1, 1):
            s = f.at_wall(side_table, side, along + sgn * (bw / 2 + sw / 2 + 0.05))
            if s is not None:
                pieces.append(f.commit(s, side))
        f.add("bed", pieces)
        return True
    return False


def kitchen_run(f: Furnisher) -> bool:
    """A run of kitchen units along one wall: fridge, cabinets, sink, cooker, with wall cabinets."""
    order = ["fridge", "kitchen-lower", "sink", "kitchen-lower", "cooker", "kitchen-lower", "kitchen-lower"]
    sides = [s for s in f.room.walls if side_length(f.room.region, s) >= 2.4]
    f.rng.shuffle(sides)
    for side in sides:
        along, floor, wall = 0.1, [], []
        for role in order:
            key = f.key(role)
            w = f.size(key)[0]
            p = f.at_wall(key, side, along + w / 2)
            if p is None:
                if floor:  # the run ends at the first obstacle
                    break
                along += 0.3  # the run has not started: step past a door
                continue
            floor.append(p)
            up = f.key("kitchen-upper")
            if role in ("kitchen-lower", "sink") and f.size(up)[0] <= w + 0.01:
                u = f.at_wall(up, side, along + w / 2, check=False)
                wall += [u] if u is not None else []
            along += w
        if len(floor) >= 3:
            f.add("kitchen", [f.commit(p, side) for p in floor] + wall, movable=False)
            return True
    return False


def locker_bank(f: Furnisher, n: int) -> bool:
    """`n` lockers side by side against a wall (the building's locker model, in grey metal)."""
    key = f.key("locker")
    w = f.size(key)[0]
    for side, along in _spots(f, None, n * w):
        start = along - n * w / 2 + w / 2
        ps = [f.at_wall(key, side, start + k * w, materials=METAL) for k in range(n)]
        if all(p is not None for p in ps):
            f.add("locker", [f.commit(p, side) for p in ps], movable=False)
            return True
    return False


def pictures(f: Furnisher, n: int) -> None:
    """`n` framed pictures at eye height on free wall spans, each showing one of the photos."""
    for _ in range(n):
        k = int(f.rng.integers(len([s for s in f.finish.surfaces if s.startswith("picture-")])))
        f.placed("picture", materials=(("Picture", f"picture-{k}"),), z=1.45)


def office(f: Furnisher) -> None:
    """A shared office: two desks, storage, a plant, a bin, something on the walls."""
    far = "".join(s for s in f.room.walls if s != f.room.region.door_side)
    for _ in range(2):
        desk_set(f, far)
    f.placed("bookcase" if f.rng.random() < 0.5 else "filing")
    if f.chance(0.5):
        f.placed("filing")
    for role, p in (("plant", 0.6), ("bin", 0.6), ("whiteboard", 0.3)):
        if f.chance(p):
            f.placed(role)
    pictures(f, int(f.rng.integers(0, 3)))
    for o in f.room.windows:
        if f.chance(0.7):
            radiator_under(f, o)


def radiator_under(f: Furnisher, window) -> None:
    """A radiator centred under a window, where it fits below the sill."""
    r = f.room.region
    key = f.key("radiator")
    mid = (window.lo + window.hi) / 2
    along = {"S": mid - r.x0, "N": r.x1 - mid, "W": r.y1 - mid, "E": mid - r.y0}[window.side]
    p = f.at_wall(key, window.side, along)
    if p is not None:
        f.add("radiator", [f.commit(p, window.side)], movable=False)


def cubicle(f: Furnisher) -> None:
    """A workstation: a desk against the back partition with its chair and computer, a pedestal."""
    back = {"N": "S", "S": "N", "E": "W", "W": "E"}.get(f.room.region.door_side, "")
    if not desk_set(f, back, computer=0.95):
        desk_set(f)
    if f.chance(0.8):
        f.placed("filing")
    for role, p in (("plant", 0.3), ("bin", 0.5)):
        if f.chance(p):
            f.placed(role)


def corridor(f: Furnisher) -> None:
    """A corridor stretch: lockers, an extinguisher, a bench, plants and bins, signs, pictures."""
    if f.chance(0.5):
        locker_bank(f, int(f.rng.integers(2, 5)))
    for role, p in (("extinguisher", 0.4), ("bench", 0.25), ("plant", 0.35), ("bin", 0.4), ("water-cooler", 0.2),
                    ("radiator", 0.3)):
        if f.chance(p):
            f.placed(role)
    if f.chance(0.3):
        f.placed("exit-sign")
    pictures(f, int(f.rng.random() < 0.4))


def aisle(f: Furnisher) -> None:
    """An aisle between cubicles: now and then a plant, a pedestal, a water cooler, a bin."""
    for role, p in (("plant", 0.3), ("filing", 0.2), ("water-cooler", 0.15), ("bin", 0.3)):
        if f.chance(p):
            f.placed(role)


def lobby(f: Furnisher) -> None:
    """A lift lobby: kept clear in front of the lift; a plant, a bin, an extinguisher, sometimes a
    bench, a radiator or a picture."""
    for role, p in (("plant", 0.6), ("bin", 0.5), ("extinguisher", 0.5), ("bench", 0.3), ("radiator", 0.3)):
        if f.chance(p):
            f.placed(role)
    pictures(f, int(f.rng.random() < 0.5))


def hallway(f: Furnisher) -> None:
    """A flat's hallway: pictures, a radiator, sometimes a plant or a bench."""
    pictures(f, int(f.rng.integers(1, 4)))
    for role, p in (("radiator", 0.4), ("plant", 0.3), ("bench", 0.2)):
        if f.chance(p):
            f.placed(role)


def living(f: Furnisher) -> None:
    """A living room: sofa, coffee table and TV, armchairs, books, plants, pictures, a table."""
    sofa_set(f)
    for role, p in (("armchair", 0.8), ("armchair", 0.4), ("bookcase", 0.7), ("chest", 0.4), ("plant", 0.8),
                    ("plant", 0.4), ("radiator", 0.5)):
        if f.chance(p):
            f.placed(role)
    if f.room.region.width * f.room.region.depth > 20 and f.chance(0.7):
        table_set(f)
    pictures(f, 1 + int(f.rng.integers(0, 3)))


def kitchen(f: Furnisher) -> None:
    """A kitchen: a run of units along a wall, a table with chairs, a plant, a bin."""
    kitchen_run(f)
    if f.chance(0.7):
        table_set(f)
    for role, p in (("plant", 0.3), ("bin", 0.5)):
        if f.chance(p):
            f.placed(role)


def bedroom(f: Furnisher) -> None:
    """A bedroom: a bed with bedside tables, a wardrobe, a chest or a desk, a plant, a picture."""
    bed_set(f)
    if f.chance(0.8):
        f.placed("wardrobe")
    if f.rng.random() < 0.5:
        f.placed("chest")
    else:
        desk_set(f, computer=0.4)
    for role, p in (("plant", 0.5), ("bookcase", 0.3), ("radiator", 0.5)):
        if f.chance(p):
            f.placed(role)
    pictures(f, int(f.rng.integers(0, 3)))


def bath(f: Furnisher) -> None:
    """A bathroom: toilet, washbasin, bath or shower, a radiator."""
    for role in ("bath", "toilet", "washbasin"):
        f.placed(role)
    if f.chance(0.5):
        f.placed("radiator")


PROGRAMMES = {"office": office, "cubicle": cubicle, "corridor": corridor, "aisle": aisle, "hallway": hallway, "lobby": lobby,
              "living": living, "kitchen": kitchen, "bedroom": bedroom, "bath": bath}
STRIP_KINDS = ("corridor", "aisle", "hallway")  # regions a route runs along, not to the centre of
