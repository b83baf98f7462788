"""The core of a building of several storeys: the lift and the stair that join its floors, carved
out of one room of the plan and present at the same x, y on every floor.

The named room becomes three regions: a lift lobby (`core`, kind `lobby`) behind the room's own
door, a lift car (`lift`) at the lobby's back wall, its door facing the lobby, and a stair
enclosure (`stair`) along one side, behind a closed fire door (a wheeled robot rides the lift;
no route enters the stair). What is left of the back strip beside the car is the lift shaft's
solid wall. Sizes are those of real lifts (docs/worlds.md, "Buildings of several storeys").
"""

from __future__ import annotations

from dataclasses import dataclass

from topobench_sim.errors import InputError
from topobench_sim.world.furniture import Element
from topobench_sim.world.geometry import Box
from topobench_sim.world.layouts import WALL_HEIGHT, Door, FloorPlan, Region

CAR_W, CAR_D = 2.0, 1.4  # m inside the car: a 1275 kg passenger lift (EN 81-70 type 3, 17 persons)
CAR_DOOR = 1.1  # m clear opening of its centre-opening doors
DOOR_H = 2.1  # m: the landing and car doors' height
LOBBY_DEPTH = 1.5  # m clear in front of the lift (the 1.5 m × 1.5 m turning space of an accessible landing)
STAIR_W = 2.5  # m: two 1.2 m flights side by side and the well between them
LIFT_SPEED = 1.0  # m/s: an office lift of a low-rise building
DOOR_TIME = 3.0  # s for the doors to close (and again to open) at a landing
CORE_ID, LIFT_ID, STAIR_ID = "core", "lift", "stair"
SOLID_KINDS = ("stair",)  # regions no route enters
NOT_TOURED = ("lift", "stair")  # regions tours never visit: the lift is ridden, not toured
FIXED_KINDS = ("lift-car", "lift-door", "fire-door")  # what no twin or storey changes: the same car, the same doors


@dataclass(frozen=True)
class _Frame:
    """A room's local frame: u along its door wall, v from the door wall inwards (U × V metres)."""

    region: Region

    @property
    def size(self) -> tuple[float, float]:  # noqa: D102
        r = self.region
        return (r.width, r.depth) if r.door_side in "NS" else (r.depth, r.width)

    def rect(self, u0: float, u1: float, v0: float, v1: float) -> tuple[float, float, float, float]:
        """World (x0, y0, x1, y1) of a local rectangle, on the plan's 0.1 m grid."""
        r, d = self.region, self.region.door_side
        if d == "S":
            xs, ys = (r.x0 + u0, r.x0 + u1), (r.y0 + v0, r.y0 + v1)
        elif d == "N":
            xs, ys = (r.x0 + u0, r.x0 + u1), (r.y1 - v1, r.y1 - v0)
        elif d == "W":
            xs, ys = (r.x0 + v0, r.x0 + v1), (r.y0 + u0, r.y0 + u1)
        else:
            xs, ys = (r.x1 - v1, r.x1 - v0), (r.y0 + u0, r.y0 + u1)
        return round(min(xs), 1), round(min(ys), 1), round(max(xs), 1), round(max(ys), 1)

    def along(self, x: float, y: float) -> float:
        """The u coordinate of a world point."""
        r = self.region
        return x - r.x0 if r.door_side in "NS" else y - r.y0


def _door_of(plan: FloorPlan, r: Region) -> Door | None:
    """The door in a room's door wall."""
    from topobench_sim.world.furnish import door_spans

    spans = [s for s in door_spans(plan, r) if s[0] == r.door_side]
    if not spans:
        return None
    lo, hi = spans[0][1], spans[0][2]
    return next(d for d in plan.doors if (d.x0, d.x1) == (lo, hi) or (d.y0, d.y1) == (lo, hi))


def core_layout(plan: FloorPlan, rid: str, file: str) -> tuple[Region, Region, Region, Door]:
    """The lobby, lift and stair regions a room becomes, and the lift's door; a room that cannot
    hold them is one line saying what it needs."""
    ids = [r.id for r in plan.regions]
    if rid not in ids:
        raise InputError(file, f"field 'core': no region {rid!r}", f"regions are {', '.join(ids)}")
    r = plan.region(rid)
    door = _door_of(plan, r)
    if r.group or not r.door_side or door is None:
        rooms = [x.id for x in plan.regions if x.door_side and not x.group]
        raise InputError(file, f"field 'core': {rid} is not a room with a door of its own",
                         f"the core replaces a room off a corridor or hallway: {', '.join(rooms) or 'this layout has none'}")
    f = _Frame(r)
    U, V = f.size
    lo, hi = sorted((f.along(door.x0, door.y0), f.along(door.x1, door.y1)))
    stair_low = (lo + hi) / 2 >= U / 2  # the stair at the end away from the door
    lobby_u = (STAIR_W, U) if stair_low else (0.0, U - STAIR_W)
    need_u, need_v = STAIR_W + CAR_W + 0.4, CAR_D + LOBBY_DEPTH
    if U < need_u - 1e-6 or V < need_v - 1e-6 or lo < lobby_u[0] + 0.1 - 1e-6 or hi > lobby_u[1] - 0.1 + 1e-6:
        raise InputError(file, f"field 'core': {rid} is {U:.1f} m along its door wall and {V:.1f} m deep, too small "
                         f"for a core (at least {need_u:.1f} × {need_v:.1f} m: a {STAIR_W:g} m stair beside a lobby "
                         f"{CAR_W + 0.4:.1f} m wide, a {CAR_D:g} m deep lift behind {LOBBY_DEPTH:g} m of lobby, and "
                         "the room's door clear of the stair)", "name a larger room, or make the rooms larger")
    mid = min(max((lo + hi) / 2, lobby_u[0] + CAR_W / 2 + 0.2), lobby_u[1] - CAR_W / 2 - 0.2)
    mid = round(mid * 10) / 10
    back = V - CAR_D
    lobby = Region(CORE_ID, "lobby", *f.rect(lobby_u[0], lobby_u[1], 0.0, back), door_side=r.door_side)
    lift = Region(LIFT_ID, "lift", *f.rect(mid - CAR_W / 2, mid + CAR_W / 2, back, V), door_side=r.door_side)
    stair = Region(STAIR_ID, "stair", *f.rect(*((0.0, STAIR_W) if stair_low else (U - STAIR_W, U)), 0.0, V))
    d = f.rect(mid - CAR_DOOR / 2, mid + CAR_DOOR / 2, back - 0.2, back + 0.2)
    return lobby, lift, stair, Door(*d)


def with_core(plan: FloorPlan, rid: str, file: str) -> FloorPlan:
    """The plan with room `rid` carved into the core (lobby, lift, stair) in its place."""
    lobby, lift, stair, door = core_layout(plan, rid, file)
    regions = []
    for r in plan.regions:
        regions += [lobby, lift, stair] if r.id == rid else [r]
    return FloorPlan(plan.size, tuple(regions), plan.doors + (door,))


def car_plan(plan: FloorPlan) -> FloorPlan:
    """The lift car alone, walled all round (its doors shut): the world a ride is seen in."""
    return FloorPlan(plan.size, (plan.region(LIFT_ID),), ())


def lift_side(lift: Region) -> tuple[str, float, float, float]:
    """The car's door wall: (side, coordinate of the wall line, door's lo and hi along it)."""
    side = lift.door_side
    line = {"S": lift.y0, "N": lift.y1, "W": lift.x0, "E": lift.x1}[side]
    a, b = (lift.x0, lift.x1) if side in "NS" else (lift.y0, lift.y1)
    mid = (a + b) / 2
    return side, line, mid - CAR_DOOR / 2, mid + CAR_DOOR / 2


def _slab(side: str, line: float, lo: float, hi: float, off: float, thick: float, z0: float, z1: float,
          mat: str) -> Box:
    """A box against a wall line: `lo`–`hi` along it, `off` metres off it (signed, towards +x/+y)."""
    c = line + off
    along, z = ((lo + hi) / 2, (z0 + z1) / 2)
    if side in "NS":
        return Box((along, c, z), (hi - lo, thick, z1 - z0), mat, 0.0, 1.0)
    return Box((c, along, z), (thick, hi - lo, z1 - z0), mat, 0.0, 1.0)


def core_fixtures(plan: FloorPlan, m: dict[str, str], closed: bool = False) -> list[Element]:
    """The lift's fittings as boxes, in materials `m` (steel, panel, doors, door): in the car a
    handrail on the back wall and the control panel beside the door; on the landing the steel door frame and a
    steel transom closing the wall above the doors; the stair's fire door on the lobby wall. `closed`: the car's
    doors shut across the opening (a ride), with the car's own fittings only."""
    lift = plan.region(LIFT_ID)
    side, line, lo, hi = lift_side(lift)
    inward = 1.0 if side in "SW" else -1.0  # from the door wall into the car
    back = {"S": lift.y1, "N": lift.y0, "W": lift.x1, "E": lift.x0}[side]
    a, b = (lift.x0, lift.x1) if side in "NS" else (lift.y0, lift.y1)
    car = [_slab(side, back, a + 0.15, b - 0.15, -inward * 0.1, 0.04, 0.88, 0.92, m["steel"]),  # handrail
           _slab(side, line, hi + 0.12, hi + 0.37, inward * 0.06, 0.02, 0.85, 1.75, m["panel"])]  # buttons
    out = [Element(f"{LIFT_ID}/car", LIFT_ID, "lift-car", tuple(car), movable=False)]
    if closed:  # two leaves meeting in the middle, their seam and edges dark
        mid = (lo + hi) / 2
        leaves = [_slab(side, line, lo - 0.02, mid - 0.004, inward * 0.07, 0.03, 0.0, DOOR_H, m["doors"]),
                  _slab(side, line, mid + 0.004, hi + 0.02, inward * 0.07, 0.03, 0.0, DOOR_H, m["doors"]),
                  _slab(side, line, mid - 0.004, mid + 0.004, inward * 0.06, 0.02, 0.0, DOOR_H, m["panel"]),
                  _slab(side, line, lo - 0.06, lo - 0.02, inward * 0.07, 0.03, 0.0, DOOR_H + 0.04, m["panel"]),
                  _slab(side, line, hi + 0.02, hi + 0.06, inward * 0.07, 0.03, 0.0, DOOR_H + 0.04, m["panel"]),
                  _slab(side, line, lo - 0.06, hi + 0.06, inward * 0.07, 0.03, DOOR_H, DOOR_H + 0.04, m["panel"])]
        out.append(Element(f"{LIFT_ID}/doors", LIFT_ID, "lift-door", tuple(leaves), movable=False))
        return out
    face = -inward * 0.065  # the landing face of the lobby wall
    frame = [_slab(side, line, lo - 0.1, lo, face, 0.03, 0.0, DOOR_H + 0.1, m["steel"]),
             _slab(side, line, hi, hi + 0.1, face, 0.03, 0.0, DOOR_H + 0.1, m["steel"]),
             _slab(side, line, lo, hi, face, 0.03, DOOR_H, DOOR_H + 0.1, m["steel"]),
             _slab(side, line, lo, hi, 0.0, 0.1, DOOR_H, WALL_HEIGHT, m["steel"])]  # the transom above the doors
    out.append(Element(f"{CORE_ID}/lift-door", CORE_ID, "lift-door", tuple(frame), movable=False))
    out.append(_fire_door(plan, m))
    return out


def _fire_door(plan: FloorPlan, m: dict[str, str]) -> Element:
    """The stair's door: a closed leaf on the lobby's wall towards the stair, near the corridor."""
    lobby, stair = plan.region(CORE_ID), plan.region(STAIR_ID)
    if lobby.door_side in "NS":
        side_x = lobby.x0 if stair.x1 <= lobby.x0 + 1e-6 else lobby.x1
        off = 0.065 if side_x == lobby.x0 else -0.065
        y0 = lobby.y0 + 0.3 if lobby.door_side == "S" else lobby.y1 - 1.2
        box = _slab("E", side_x, y0, y0 + 0.9, off, 0.04, 0.0, DOOR_H - 0.05, m["door"])
    else:
        side_y = lobby.y0 if stair.y1 <= lobby.y0 + 1e-6 else lobby.y1
        off = 0.065 if side_y == lobby.y0 else -0.065
        x0 = lobby.x0 + 0.3 if lobby.door_side == "W" else lobby.x1 - 1.2
        box = _slab("N", side_y, x0, x0 + 0.9, off, 0.04, 0.0, DOOR_H - 0.05, m["door"])
    return Element(f"{CORE_ID}/fire-door", CORE_ID, "fire-door", (box,), movable=False)


def storey_id(k: int, rid: str) -> str:
    """The building-wide id of region `rid` on storey k."""
    return f"s{k}/{rid}"


def split_storey_id(token: str) -> tuple[int, str] | None:
    """(storey, region) of an id `s<k>/<region>`, or None for a plain id."""
    head, sep, rid = token.partition("/")
    if not sep or not head.startswith("s") or not head[1:].isdigit():
        return None
    return int(head[1:]), rid
