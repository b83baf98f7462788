"""Routes that change floor through a building's lift (world/storeys.py, world/core.py).

Waypoints are building-wide region ids (`s<k>/<region>`, or `s<k>/x,y`). Between waypoints on one
storey a route is plan_route's; where the next waypoint is on another storey the robot walks into
the lift car (to the car's centre), the doors close, the car rides, the robot turns round in place
to face the doors, the doors open, and it walks out on the other floor. Across the ride the robot
does not move in the plane (its yaw turns; the odometry of those steps is a turn in place), its
travelled distance `s` does not grow (s is the robot's own travel), time does, and the floor under
it rises or falls at the lift's speed.

A test tour driven as a second robot would (routes/motion.py `drive`, given a TestMotion) is driven
by the same model on every walked stretch of every storey, on that storey's walkable grid: off the
planned line, at its speed, looking around, at its camera's height and pitch; inside the car it keeps
to the planned line and stops at the car's centre, as a planned route does. Walking keyframes then
come at the motion's rate (their t the drive's), and each ride adds its own time as above.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from topobench_sim.errors import InputError
from topobench_sim.routes.motion import MOTION_SEED_TAG, TRACE_EVERY, TestMotion, drive
from topobench_sim.routes.plan import Route, RouteSpec, nearest_first, plan_route, planned_path, regions_of
from topobench_sim.world.core import DOOR_TIME, LIFT_ID, LIFT_SPEED, storey_id
from topobench_sim.world.geodesic import GeodesicOracle

SPEED = 0.6  # m/s walking, as render/traversal.py's timestamps
RIDE_FRAME_S = 2.0  # s between keyframes while the robot stands in the car (its camera keeps running)
LEG_SEED = 7919  # keeps each floor's heading jitter its own


@dataclass(frozen=True)
class StoreyRoute:
    """A route through a building: the planar keyframes (`route`, with building-wide region ids),
    per keyframe the storey whose floor the robot is on (during a ride, the nearest), the height of
    the floor under it, its time, and whether it is inside the car with the doors shut. A driven tour's
    `route` also carries t (the same times), its camera's height and pitch, and its trace (the driven
    line, every storey's one after the other), `trace_storey` the storey of each trace point."""

    route: Route
    storey: np.ndarray
    floor_z: np.ndarray
    t: np.ndarray
    riding: np.ndarray
    trace_storey: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.route.s)


def _legs(building, waypoints: tuple[str, ...]) -> list[tuple[int, list[str]]]:
    """Consecutive waypoints grouped by storey: (storey, waypoints within it)."""
    legs: list[tuple[int, list[str]]] = []
    for token in waypoints:
        k, local = building.locate(token)
        if legs and legs[-1][0] == k:
            legs[-1][1].append(local)
        else:
            legs.append((k, [local]))
    return legs


def _to_the_end(r: Route, end: np.ndarray, spacing: float) -> Route:
    """The route with a last keyframe exactly at `end` (resampling stops short of it by < spacing):
    the robot stands in the middle of the car. A keyframe nearer than half the spacing moves there."""
    gap = float(np.hypot(*(end - r.xy[-1])))
    if gap < 1e-6:
        return r
    if gap < spacing / 2 and len(r.s) > 1:
        return Route(np.vstack([r.xy[:-1], end]), r.yaw, r.s, r.regions)
    return Route(np.vstack([r.xy, end]), np.r_[r.yaw, r.yaw[-1]], np.r_[r.s, r.s[-1] + gap], r.regions + (r.regions[-1],))


def _from_the_start(r: Route, start: np.ndarray, spacing: float) -> Route:
    """The route with a first keyframe exactly at `start` (the path begins at the centre of the grid
    cell nearest it): the robot walks out from where it stood in the car."""
    gap = float(np.hypot(*(start - r.xy[0])))
    if gap < 1e-6:
        return r
    if gap < spacing / 2 and len(r.s) > 1:
        return Route(np.vstack([start, r.xy[1:]]), r.yaw, r.s, r.regions)
    return Route(np.vstack([start, r.xy]), np.r_[r.yaw[0], r.yaw], np.r_[0.0, r.s + gap], (r.regions[0],) + r.regions)


def _ride(yaw0: float, yaw1: float, z0: float, z1: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """The keyframes in the shut car between walking in and walking out — times after the doors
    start closing, yaw turning from yaw0 to yaw1 (the robot turns round in place to face the doors,
    done by the last), floor height — and the stop's duration (doors closing, the travel at
    LIFT_SPEED, doors opening). Keyframes fall while the car travels with its doors shut, every
    RIDE_FRAME_S seconds, at least three."""
    travel = abs(z1 - z0) / LIFT_SPEED
    duration = 2 * DOOR_TIME + travel
    n = max(3, int(round(travel / RIDE_FRAME_S)) + 1)
    t = DOOR_TIME + travel * np.arange(1, n + 1) / (n + 1)
    turn = math.atan2(math.sin(yaw1 - yaw0), math.cos(yaw1 - yaw0))
    yaw = yaw0 + turn * np.arange(1, n + 1) / n
    return t, np.arctan2(np.sin(yaw), np.cos(yaw)), z0 + (z1 - z0) * (t - DOOR_TIME) / travel, duration


def _driven_leg(building, k: int, wps: list[str], spec: RouteSpec, motion: TestMotion, seed: int,
                into: bool, out_of: bool) -> Route:
    """One storey's stretch of a driven tour: the planned line through its waypoints (begun at the car's
    centre when it comes out of the car, ended there when it goes in) driven by `drive` on the storey's
    walkable grid, holding the planned line inside the car."""
    world = building.storeys[k]
    lift = building.lift_xy()
    path = planned_path(world, GeodesicOracle(world.free), RouteSpec(tuple(wps), spec.spacing, spec.heading_jitter_deg,
                                                                     seed))
    path = np.vstack(([lift] if out_of else []) + [path] + ([lift] if into else []))
    d = drive(path, world.free, motion, (seed, MOTION_SEED_TAG), spec.heading_jitter_deg, held=building.lift_mask())
    trace = np.concatenate([d.line[::TRACE_EVERY], d.line[-1:]])
    return Route(d.xy, d.yaw, d.s, regions_of(world, d.xy), t=d.t, height=d.height, pitch=d.pitch, trace=trace)


def _legs_routes(building, spec: RouteSpec, motion: TestMotion | None) -> list[tuple[int, Route]]:
    """Each storey's stretch of the route, planned every `spacing` metres or driven by `motion`, from and
    to the car's centre where it rides the lift."""
    legs = _legs(building, spec.waypoints)
    lift = building.lift_xy()
    here = f"{float(lift[0])!r},{float(lift[1])!r}"
    parts = []
    for n, (k, tokens) in enumerate(legs):
        wps = ([here] if n else []) + tokens + ([here] if n < len(legs) - 1 else [])
        seed = spec.seed + LEG_SEED * n
        if motion is not None:
            parts.append((k, _driven_leg(building, k, wps, spec, motion, seed, n < len(legs) - 1, n > 0)))
            continue
        world = building.storeys[k]
        leg = plan_route(world, GeodesicOracle(world.free), RouteSpec(tuple(wps), spec.spacing, spec.heading_jitter_deg, seed))
        if n < len(legs) - 1:
            leg = _to_the_end(leg, lift, spec.spacing)
        if n:
            leg = _from_the_start(leg, lift, spec.spacing)
        parts.append((k, leg))
    return parts


def plan_storey_route(building, spec: RouteSpec, motion: TestMotion | None = None) -> StoreyRoute:
    """Plan a route through a building's waypoints, riding the lift wherever the next one is on another
    storey; keyframes every `spacing` metres of walking — or, given a `motion`, every stretch driven as a
    test robot would, keyframes at its rate — and every RIDE_FRAME_S seconds of a ride."""
    parts = _legs_routes(building, spec, motion)
    lift = building.lift_xy()
    xy, yaw, s, regions, storey, floor_z, t, riding = [], [], [], [], [], [], [], []
    s0 = t0 = 0.0
    for n, (k, leg) in enumerate(parts):
        if n:  # the ride from the previous storey, in the car
            pk, prev = parts[n - 1]
            rt, ryaw, rz, duration = _ride(float(prev.yaw[-1]), float(leg.yaw[0]), building.base_z(pk), building.base_z(k))
            near = [pk if abs(z - building.base_z(pk)) <= abs(z - building.base_z(k)) else k for z in rz]
            xy.append(np.repeat(lift[None, :], len(rt), axis=0))
            yaw.append(ryaw)
            s.append(np.full(len(rt), s0))
            regions += [storey_id(j, LIFT_ID) for j in near]
            storey.append(np.array(near))
            floor_z.append(rz)
            t.append(t0 + rt)
            riding.append(np.ones(len(rt), bool))
            t0 += duration
        walk = leg.s / SPEED if leg.t is None else leg.t  # a driven stretch keeps its own clock
        xy.append(leg.xy)
        yaw.append(leg.yaw)
        s.append(s0 + leg.s)
        regions += [storey_id(k, r) if r else "" for r in leg.regions]
        storey.append(np.full(len(leg.s), k))
        floor_z.append(np.full(len(leg.s), building.base_z(k)))
        t.append(t0 + walk)
        riding.append(np.zeros(len(leg.s), bool))
        s0, t0 = s0 + float(leg.s[-1]), t0 + float(walk[-1])
    times = np.concatenate(t)
    if motion is None:
        route = Route(np.concatenate(xy), np.concatenate(yaw), np.concatenate(s), tuple(regions))
        return StoreyRoute(route, np.concatenate(storey), np.concatenate(floor_z), times, np.concatenate(riding))
    first = parts[0][1]
    route = Route(np.concatenate(xy), np.concatenate(yaw), np.concatenate(s), tuple(regions), t=times,
                  height=first.height, pitch=first.pitch, trace=np.concatenate([leg.trace for _, leg in parts]))
    trace_storey = np.concatenate([np.full(len(leg.trace), k) for k, leg in parts])
    return StoreyRoute(route, np.concatenate(storey), np.concatenate(floor_z), times, np.concatenate(riding),
                       trace_storey)


def storey_tour(building, regions: list[str], start: str) -> tuple[str, ...]:
    """Visit every region in `regions` (building-wide ids) once: storey by storey, the start's first,
    then the others from the lowest; within a storey the nearest unvisited region next (by route
    distance on its floor), from the start, or on a storey arrived at by lift from the region nearest
    the lift — so a tour rides the lift once per storey it changes to."""
    if start not in regions:
        raise InputError(start, "the tour's start is not among its regions")
    by_storey: dict[int, list[str]] = {}
    for r in regions:
        by_storey.setdefault(building.locate(r)[0], []).append(r)
    first = building.locate(start)[0]
    order = [first] + sorted(k for k in by_storey if k != first)
    out: list[str] = []
    for k in order:
        todo = by_storey[k]
        world = building.storeys[k]
        local = [building.locate(r)[1] for r in todo]
        here = start if k == first else min(todo, key=lambda r: _to_lift(building, r))
        visited = nearest_first(world, local, building.locate(here)[1])
        out += [todo[local.index(v)] for v in visited]
    return tuple(out)


def _to_lift(building, region: str) -> tuple[float, str]:
    """How far a region's centre is from the lift (where a tour arriving on its storey starts)."""
    k, xy = building.centre(region)
    return float(np.hypot(*(xy - building.lift_xy()))), region


