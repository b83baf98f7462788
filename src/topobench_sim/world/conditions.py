"""Appearance conditions of a traversal: lighting ("time of day"), moved objects, added clutter."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from topobench_sim.world.furniture import Element
from topobench_sim.world.geometry import Box
from topobench_sim.world.pieces import Piece


@dataclass(frozen=True)
class Lighting:
    """Ambient colour, a sun (directional) and ceiling lamps (point lights). The ambient (sky light)
    and the sun are what comes from outside: they light the sky and ground seen through the windows,
    and the window light and sun patches they let in (docs/worlds.md, "The outdoors")."""

    ambient: tuple[float, float, float]
    sun_colour: tuple[float, float, float]
    sun_intensity: float
    sun_azimuth_deg: float
    sun_elevation_deg: float
    lamp_colour: tuple[float, float, float]
    lamp_intensity: float


NIGHT_OUTSIDE = 0.02  # street-lit paving against a moonlit sky (docs/worlds.md, "The outdoors")

LIGHTING_PRESETS: dict[str, Lighting] = {
    "day": Lighting((0.42, 0.42, 0.42), (1.0, 0.98, 0.92), 2.6, 35.0, 40.0, (1.0, 0.97, 0.9), 3.0),
    "dusk": Lighting((0.22, 0.17, 0.14), (1.0, 0.62, 0.35), 1.6, 250.0, 12.0, (1.0, 0.8, 0.55), 6.0),
    # at night what comes from outside is street-lit paving (about 10 lx, against 10⁴ lx and more by day): sky light
    # and moon at NIGHT_OUTSIDE of a moonlit sky's (itself 0.04–0.16 of the day's), about 10⁻³ of the day's
    "night": Lighting(tuple(a * NIGHT_OUTSIDE for a in (0.05, 0.06, 0.09)), (0.5, 0.6, 1.0), 0.15 * NIGHT_OUTSIDE,
                      0.0, 60.0, (0.9, 0.92, 1.0), 9.0),
}

CLOUD_DRIFT_SEED = 23  # the sky's texture offset is drawn from [condition seed, this]


@dataclass(frozen=True)
class Condition:
    """How a traversal's world looks: a lighting preset scaled and tinted, a share of movable
    objects shifted, a number of clutter objects added (boxes in the procedural style, small
    catalog models — books, cups, bags, boxes, plants — in the catalog style) and, in the catalog
    style, people standing beside the route."""

    lighting: str = "day"
    intensity: float = 1.0
    tint: tuple[float, float, float] = (1.0, 1.0, 1.0)
    moved: float = 0.0
    clutter: int = 0
    seed: int = 0
    people: int = 0

    @property
    def name(self) -> str:
        """A short label for meta.json's `condition`."""
        parts = [self.lighting]
        if self.intensity != 1.0:
            parts.append(f"x{self.intensity:g}")
        if self.moved:
            parts.append(f"moved{self.moved:g}")
        if self.clutter:
            parts.append(f"clutter{self.clutter}")
        if self.people:
            parts.append(f"people{self.people}")
        return "-".join(parts)

    def resolved_lighting(self) -> Lighting:
        """The preset with intensity and tint applied."""
        base = LIGHTING_PRESETS[self.lighting]
        t = np.array(self.tint)
        k = self.intensity
        return Lighting(tuple(np.clip(np.array(base.ambient) * t * k, 0, 1)), tuple(np.array(base.sun_colour) * t),
                        base.sun_intensity * k, base.sun_azimuth_deg, base.sun_elevation_deg,
                        tuple(np.array(base.lamp_colour) * t), base.lamp_intensity * k)


def apply_condition(elements: tuple[Element, ...], condition: Condition, regions, clutter_material: str,
                    world=None, route_xy: np.ndarray | None = None) -> tuple[Element, ...]:
    """Elements as this condition shows them: some shifted along their wall, clutter added; in a
    catalog world (`world` given) clutter is small catalog models and people stand beside the route."""
    rng = np.random.default_rng([condition.seed, 7])
    by_id = {r.id: r for r in regions}
    out = list(elements)
    floor = [_rects(e) for e in out]  # each element's floor rectangles, as it stands now
    for i, e in enumerate(elements):
        if e.movable and condition.moved > 0 and rng.random() < condition.moved:
            yaw = e.yaw
            shift = float(rng.uniform(0.2, 0.4)) * (1 if rng.random() < 0.5 else -1)
            moved = e.moved(shift * math.cos(yaw), shift * math.sin(yaw))
            others = [r for j, rects in enumerate(floor) if j != i for r in rects]
            if _stays_clear(moved, by_id.get(e.region), others, route_xy):
                out[i], floor[i] = moved, _rects(moved)
    catalog = world is not None and world.recipe.style == "catalog"
    regions = [r for r in regions if r.width > 2 and r.depth > 2]
    if catalog:
        out += _catalog_clutter(world, out, condition.clutter, rng, regions, route_xy)
        out += _people(world, condition.people, np.random.default_rng([condition.seed, 8]), route_xy)
        return tuple(out)
    for i in range(condition.clutter if regions else 0):
        r = regions[int(rng.integers(len(regions)))]
        s = float(rng.uniform(0.25, 0.5))
        side = int(rng.integers(4))
        t = float(rng.uniform(0.2, 0.8))
        x = [r.x0 + 0.2 + s / 2, r.x1 - 0.2 - s / 2, r.x0 + t * r.width, r.x0 + t * r.width][side]
        y = [r.y0 + t * r.depth, r.y0 + t * r.depth, r.y0 + 0.2 + s / 2, r.y1 - 0.2 - s / 2][side]
        box = Box((x, y, s / 2), (s, s * 0.8, s), clutter_material, float(rng.uniform(0, math.pi)), 0.4)
        out.append(Element(f"{r.id}/clutter-{i}", r.id, "clutter", (box,)))
    return tuple(out)


Rect = tuple[float, float, float, float]
ROUTE_CLEAR = 0.45  # metres from the route's keyframes kept free of moved objects and clutter


def _rects(e: Element, floor: bool = True) -> list[Rect]:
    """Bounding rectangles (x0, y0, x1, y1) of an element's parts: those that stand on the floor
    (below 1 m), or all of them."""
    parts = [(p.footprint(), p.z) for p in e.pieces] + [(b.footprint(), b.center[2] - b.size[2] / 2) for b in e.boxes]
    return [(*fp.min(axis=0), *fp.max(axis=0)) for fp, z in parts if z < 1.0 or not floor]


def _footprints(elements) -> list[Rect]:
    return [r for e in elements for r in _rects(e)]


def _overlaps(a: Rect, b: Rect) -> bool:
    return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]


def _near_route(rect: Rect, route_xy: np.ndarray | None, clear: float = ROUTE_CLEAR) -> bool:
    """Whether a rectangle comes within `clear` of any keyframe of the route."""
    if route_xy is None or not len(route_xy):
        return False
    dx = np.maximum(np.maximum(rect[0] - route_xy[:, 0], route_xy[:, 0] - rect[2]), 0.0)
    dy = np.maximum(np.maximum(rect[1] - route_xy[:, 1], route_xy[:, 1] - rect[3]), 0.0)
    return bool(np.min(np.hypot(dx, dy)) < clear)


def _stays_clear(e: Element, region, others: list[Rect], route_xy: np.ndarray | None) -> bool:
    """Whether a moved element stays inside its room, off everything else on the floor and off
    the route: a condition moves a chair along its wall, never through a wall or into the robot."""
    for rect in _rects(e, floor=False):
        if region is not None and (rect[0] < region.x0 - 1e-6 or rect[2] > region.x1 + 1e-6
                                   or rect[1] < region.y0 - 1e-6 or rect[3] > region.y1 + 1e-6):
            return False
    return not any(any(_overlaps(rect, t) for t in others) or _near_route(rect, route_xy) for rect in _rects(e))


def _walkable(world, rect: Rect) -> bool:
    """Whether the centre of a rectangle is on the world's walkable floor."""
    from topobench_sim.world.layouts import RES

    r, c = int((rect[1] + rect[3]) / 2 / RES), int((rect[0] + rect[2]) / 2 / RES)
    return 0 <= r < world.free.shape[0] and 0 <= c < world.free.shape[1] and bool(world.free[r, c])


def _catalog_clutter(world, elements, n: int, rng: np.random.Generator, regions,
                     route_xy: np.ndarray | None = None) -> list[Element]:
    """Small catalog models on the floor near walls, clear of the furniture, on walkable floor and
    off the route."""
    from topobench_sim.assets import load_assets
    from topobench_sim.world.finish import ROLES

    assets = load_assets()
    taken = _footprints(elements)
    out = []
    for i in range(n if regions else 0):
        for _ in range(20):
            r = regions[int(rng.integers(len(regions)))]
            key = ROLES["clutter"][int(rng.integers(len(ROLES["clutter"])))]
            m = assets.model(key)
            x = float(rng.uniform(r.x0 + 0.3, r.x1 - 0.3))
            y = float(rng.choice([rng.uniform(r.y0 + 0.25, r.y0 + 0.6), rng.uniform(r.y1 - 0.6, r.y1 - 0.25)]))
            piece = Piece(key, x, y, 0.0, float(rng.uniform(0, 2 * math.pi)), (m.width, m.depth, m.height))
            fp = piece.footprint()
            box = (*fp.min(axis=0), *fp.max(axis=0))
            if any(_overlaps(box, t) for t in taken) or _near_route(box, route_xy) or not _walkable(world, box):
                continue
            taken.append(box)
            out.append(Element(f"{r.id}/clutter-{i}", r.id, "clutter", (), True, (piece,)))
            break
    return out


def _people(world, n: int, rng: np.random.Generator, route_xy: np.ndarray | None) -> list[Element]:
    """People (the Characters category) standing beside the route, never on it: at least 0.7 m
    from every keyframe, on walkable floor."""
    from topobench_sim.assets import load_assets
    from topobench_sim.world.finish import ROLES
    from topobench_sim.world.layouts import RES

    if not n or route_xy is None or len(route_xy) < 8:
        return []
    assets = load_assets()
    out = []
    for i in range(n):
        for _ in range(40):
            k = int(rng.integers(3, len(route_xy) - 3))
            d = route_xy[k + 1] - route_xy[k - 1]
            d = d / max(float(np.hypot(*d)), 1e-9)
            side = np.array([-d[1], d[0]]) * (1 if rng.random() < 0.5 else -1)
            p = route_xy[k] + side * float(rng.uniform(0.8, 1.2)) + d * float(rng.uniform(-0.5, 0.5))
            r, c = int(p[1] / RES), int(p[0] / RES)
            if not (0 <= r < world.free.shape[0] and 0 <= c < world.free.shape[1]) or not world.free[r, c]:
                continue
            if np.min(np.hypot(*(route_xy - p).T)) < 0.7:
                continue
            key = ROLES["person"][int(rng.integers(len(ROLES["person"])))]
            m = assets.model(key)
            yaw = float(rng.uniform(0, 2 * math.pi))
            back = p - np.array([-math.sin(yaw), math.cos(yaw)]) * m.depth / 2
            region = world.region_at(*p)
            out.append(Element(f"{region.id if region else 'out'}/person-{i}", region.id if region else "", "person", (),
                               True, (Piece(key, float(back[0]), float(back[1]), 0.0, yaw, (m.width, m.depth, m.height)),)))
            break
    return out
