"""Route distance in a building of several storeys (DESIGN §3: "between storeys through their core").

One walkable grid per storey (world/geodesic.py), joined where the lift car stands: the robot
walks into the car on one floor, rides, and walks out on another. A route between floors is the
walk to a cell of the car, the vertical travel between the two floors' levels, and the walk from
that cell on the other floor; within a floor it is the floor's own geodesic — exactly today's
numbers, since a detour through another floor returns to the same car cell and cannot be shorter.
The stair is left out: a wheeled robot cannot climb it (and a dog-leg stair is the longer way).

Points are (x, y, z) with z the camera's height (its storey's level plus the camera's mounting
height). A point in the car between two levels is in the lift mid-ride: it reaches either level by
riding. A test platform whose camera is mounted at another height (routes/motion.py TestMotion
camera_height) stands on a storey at that storey's level plus its offset (`StoreyGrid.offsets`); a
point outside the car always stands on the storey whose level is nearest (only the car rides), and
walking on a storey is the floor's geodesic whatever the camera's height. A point mid-ride is taken
for the scene camera's (its levels), which for a test platform's camera errs by at most the heights'
difference, on the few keyframes of a ride.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.sparse.csgraph import dijkstra

from topobench_sim.world.geodesic import GeodesicOracle

LEVEL_TOL = 1e-6  # m: a point this close to a storey's level stands on that storey
CHUNK = 64  # rows per min-plus block (memory: CHUNK × lift cells × columns)


@dataclass(frozen=True)
class StoreyGrid:
    """What a building's route oracle is made from: each storey's walkable grid, the camera's level
    on each storey, the cells the lift car covers (the same on every storey), and the offsets (m) from
    those levels of other cameras that traverse the building (a test platform's)."""

    frees: tuple[np.ndarray, ...]
    levels: tuple[float, ...]
    lift: np.ndarray
    offsets: tuple[float, ...] = ()

    def oracle(self) -> "StoreyOracle":
        """The route oracle of these grids."""
        return StoreyOracle(self)


class StoreyOracle:
    """Route distances between (x, y, z) points of a building of storeys joined by a lift."""

    def __init__(self, grid: StoreyGrid) -> None:
        self.grid = grid
        self.floors = [GeodesicOracle(f) for f in grid.frees]
        self.levels = np.asarray(grid.levels, float)
        common = np.logical_and.reduce([np.asarray(f, bool) for f in grid.frees]) & np.asarray(grid.lift, bool)
        self.lift_cells = np.flatnonzero(common)  # car cells walkable on every storey
        self._lift_field = [dijkstra(o.graph, directed=True, indices=o._node[self.lift_cells]) if len(self.lift_cells)
                            else np.zeros((0, o.graph.shape[0])) for o in self.floors]
        self._in_lift = np.zeros(grid.lift.size, bool)
        self._in_lift[self.lift_cells] = True

    def storey_of(self, z: np.ndarray) -> np.ndarray:
        """The storey whose level is nearest each height."""
        return np.argmin(np.abs(np.asarray(z, float)[:, None] - self.levels[None, :]), axis=1)

    def _stance(self, pts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Per point, the storey it stands on (−1: mid-ride in the car) and its camera's offset from the
        scene camera's (0 mid-ride): on a level of any camera, or, outside the car, on the storey whose
        level is nearest (only the car rides)."""
        offsets = np.r_[0.0, np.asarray(self.grid.offsets, float)]
        gaps = np.abs(pts[:, 2][:, None, None] - (self.levels[None, :] + offsets[:, None])[None])  # (n, cams, storeys)
        g, k = np.unravel_index(np.argmin(gaps.reshape(len(pts), -1), axis=1), gaps.shape[1:])
        standing = (gaps[np.arange(len(pts)), g, k] <= LEVEL_TOL) | ~self._in_lift[self.floors[0].cell(pts)]
        return np.where(standing, k, -1), np.where(standing, offsets[g], 0.0)

    def _attachments(self, pts: np.ndarray) -> list[list[tuple[int, float]]]:
        """Per point, (storey, vertical travel to its level): one where it stands; mid-ride, the two
        levels around it (or the nearest, beyond the lowest or highest) — the scene camera's levels: a
        test platform's camera mid-ride is taken for it, off by at most their heights' difference."""
        out = []
        for z, k in zip(pts[:, 2], self._stance(pts)[0]):
            if k >= 0:
                out.append([(int(k), 0.0)])
                continue
            below = [i for i in range(len(self.levels)) if self.levels[i] < z]
            above = [i for i in range(len(self.levels)) if self.levels[i] > z]
            near = ([max(below, key=lambda i: self.levels[i])] if below else []) + \
                   ([min(above, key=lambda i: self.levels[i])] if above else [])
            out.append([(i, float(abs(z - self.levels[i]))) for i in near])
        return out

    def distances(self, a: np.ndarray, b: np.ndarray | None = None) -> np.ndarray:
        """(len(a), len(b)) route distances in metres between (x, y, z) points (b defaults to a); inf
        where unreachable."""
        a = np.atleast_2d(np.asarray(a, float))
        b = a if b is None else np.atleast_2d(np.asarray(b, float))
        att_a, att_b = self._attachments(a), self._attachments(b)
        out = np.full((len(a), len(b)), np.inf)
        for s in range(len(self.floors)):
            rows = [(i, c) for i, at in enumerate(att_a) for k, c in at if k == s]
            if not rows:
                continue
            ia, ca = np.array([i for i, _ in rows]), np.array([c for _, c in rows])
            oracle = self.floors[s]
            na = oracle._node[oracle.cell(a[ia])]
            uniq, inv = np.unique(na, return_inverse=True)
            field = dijkstra(oracle.graph, directed=True, indices=uniq)[inv]  # (rows, nodes of storey s)
            for t in range(len(self.floors)):
                cols = [(j, c) for j, at in enumerate(att_b) for k, c in at if k == t]
                if not cols:
                    continue
                jb, cb = np.array([j for j, _ in cols]), np.array([c for _, c in cols])
                nb = self.floors[t]._node[self.floors[t].cell(b[jb])]
                d = field[:, nb] if s == t else self._across(field, s, t, nb)
                d = d + ca[:, None] + cb[None, :]
                np.minimum.at(out, (ia[:, None], jb[None, :]), d)
        self._ride_pairs(a, b, out)
        return out

    def _across(self, field: np.ndarray, s: int, t: int, nb: np.ndarray) -> np.ndarray:
        """Walk on storey s to a car cell, ride to storey t, walk on: min over the car's cells."""
        if not len(self.lift_cells):
            return np.full((len(field), len(nb)), np.inf)
        to_car = field[:, self.floors[s]._node[self.lift_cells]]  # (rows, cells)
        from_car = self._lift_field[t][:, nb]  # (cells, cols)
        ride = abs(self.levels[s] - self.levels[t])
        out = np.empty((len(field), len(nb)))
        for i in range(0, len(field), CHUNK):
            out[i:i + CHUNK] = (to_car[i:i + CHUNK, :, None] + from_car[None, :, :]).min(axis=1)
        return out + ride

    def _ride_pairs(self, a: np.ndarray, b: np.ndarray, out: np.ndarray) -> None:
        """Two points both in the car: the ride between their heights (each camera's taken back to the scene
        camera's) and the step across the car."""
        la = self._in_lift[self.floors[0].cell(a)]
        lb = self._in_lift[self.floors[0].cell(b)]
        if not la.any() or not lb.any():
            return
        ia, jb = np.flatnonzero(la), np.flatnonzero(lb)
        planar = self.floors[0].distances(a[ia], b[jb])
        ha = a[ia, 2] - self._stance(a[ia])[1]  # the scene camera's height at the car's place on the ride
        hb = b[jb, 2] - self._stance(b[jb])[1]
        d = planar + np.abs(ha[:, None] - hb[None, :])
        np.minimum.at(out, (ia[:, None], jb[None, :]), d)


def route_oracle(grid):
    """The route oracle of a world's walkable grid (one storey) or of a building's StoreyGrid."""
    return grid.oracle() if isinstance(grid, StoreyGrid) else GeodesicOracle(grid)
