"""Route distance in a building of several storeys (DESIGN §3: "between storeys through their core").

One walkable grid per storey (world/geodesic.py), joined where the lift car stands: the robot
walks into the car on one floor, rides, and walks out on another. A route between floors is the
walk to a cell of the car, the vertical travel between the two floors' levels, and the walk from
that cell on the other floor; within a floor it is the floor's own geodesic — exactly today's
numbers, since a detour through another floor returns to the same car cell and cannot be shorter.
The stair is left out: a wheeled robot cannot climb it (and a dog-leg stair is the longer way).

Points are (x, y, z) with z the camera's height (its storey's level plus the camera's mounting
height). A point between two levels is in the lift mid-ride: it reaches either level by riding.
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
    on each storey, and the cells the lift car covers (the same on every storey)."""

    frees: tuple[np.ndarray, ...]
    levels: tuple[float, ...]
    lift: np.ndarray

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

    def _attachments(self, pts: np.ndarray) -> list[list[tuple[int, float]]]:
        """Per point, (storey, vertical travel to its level): one on a level, the two levels around
        it mid-ride (or the nearest, beyond the lowest or highest)."""
        out = []
        for z in pts[:, 2]:
            dz = z - self.levels
            k = int(np.argmin(np.abs(dz)))
            if abs(dz[k]) <= LEVEL_TOL:
                out.append([(k, 0.0)])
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
        """Two points both in the car: the ride between their heights and the step across the car."""
        la = self._in_lift[self.floors[0].cell(a)]
        lb = self._in_lift[self.floors[0].cell(b)]
        if not la.any() or not lb.any():
            return
        ia, jb = np.flatnonzero(la), np.flatnonzero(lb)
        planar = self.floors[0].distances(a[ia], b[jb])
        d = planar + np.abs(a[ia, 2][:, None] - b[jb, 2][None, :])
        np.minimum.at(out, (ia[:, None], jb[None, :]), d)


def route_oracle(grid):
    """The route oracle of a world's walkable grid (one storey) or of a building's StoreyGrid."""
    return grid.oracle() if isinstance(grid, StoreyGrid) else GeodesicOracle(grid)
