"""The route-distance oracle: shortest paths through the walkable grid (DESIGN §3).

Moves to the 16 neighbours (orthogonal, diagonal and knight steps) keep the grid's length
error under 3% against true geodesics; a move is allowed only when the cells it sweeps are free.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.ndimage import distance_transform_edt
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from topobench_sim.world.layouts import RES

# (dx, dy) moves and the cells (relative to the start) each one sweeps besides its end.
MOVES: tuple[tuple[int, int, tuple[tuple[int, int], ...]], ...] = tuple(
    [(dx, dy, ()) for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1))]
    + [(dx, dy, ((dx, 0), (0, dy))) for dx in (1, -1) for dy in (1, -1)]
    + [(dx, dy, ((0, int(math.copysign(1, dy))), (dx, int(math.copysign(1, dy)))) if abs(dy) == 2
        else ((int(math.copysign(1, dx)), 0), (int(math.copysign(1, dx)), dy)))
       for dx, dy in ((1, 2), (-1, 2), (1, -2), (-1, -2), (2, 1), (2, -1), (-2, 1), (-2, -1))])


def grid_graph(free: np.ndarray, res: float = RES) -> csr_matrix:
    """Sparse graph over the free cells, node k the k-th free cell in row-major order (occupied cells
    are no nodes: a shortest-path search then touches only the floor). It is symmetric: every move
    has its reverse, and both sweep the same cells."""
    ny, nx = free.shape
    rows, cols, weights = [], [], []
    idx = np.arange(ny * nx).reshape(ny, nx)
    node = np.full(ny * nx, -1, np.intp)
    node[np.flatnonzero(free)] = np.arange(int(free.sum()))

    def shifted(dx: int, dy: int) -> np.ndarray:
        out = np.zeros_like(free)
        ys, yd = (slice(0, ny - dy), slice(dy, ny)) if dy >= 0 else (slice(-dy, ny), slice(0, ny + dy))
        xs, xd = (slice(0, nx - dx), slice(dx, nx)) if dx >= 0 else (slice(-dx, nx), slice(0, nx + dx))
        out[ys, xs] = free[yd, xd]
        return out

    for dx, dy, swept in MOVES:
        ok = free & shifted(dx, dy)
        for sx, sy in swept:
            ok &= shifted(sx, sy)
        src = idx[ok]
        rows.append(node[src])
        cols.append(node[src + dy * nx + dx])
        weights.append(np.full(src.size, math.hypot(dx, dy) * res))
    n = int(free.sum())
    return csr_matrix((np.concatenate(weights), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n))


class GeodesicOracle:
    """Route distance between any two points of a world's floor plan."""

    def __init__(self, free: np.ndarray, res: float = RES) -> None:
        self.free = np.asarray(free, bool)
        self.res = res
        self.graph = grid_graph(self.free, res)
        self._cells = np.flatnonzero(self.free)  # graph node → grid cell
        self._node = np.full(self.free.size, -1, np.intp)  # grid cell → graph node (−1: occupied)
        self._node[self._cells] = np.arange(len(self._cells))
        # For snapping: the nearest free cell of every cell.
        _, (iy, ix) = distance_transform_edt(~self.free, return_indices=True)
        self._snap = iy * self.free.shape[1] + ix

    def cell(self, xy: np.ndarray) -> np.ndarray:
        """Index of the free cell nearest to each (x, y) point."""
        xy = np.atleast_2d(np.asarray(xy, float))
        ny, nx = self.free.shape
        col = np.clip((xy[:, 0] / self.res).astype(int), 0, nx - 1)
        row = np.clip((xy[:, 1] / self.res).astype(int), 0, ny - 1)
        return self._snap[row, col]

    def cell_xy(self, cells: np.ndarray) -> np.ndarray:
        """Centre (x, y) of cells."""
        nx = self.free.shape[1]
        cells = np.asarray(cells)
        return np.stack([(cells % nx + 0.5) * self.res, (cells // nx + 0.5) * self.res], axis=-1)

    def distances(self, a: np.ndarray, b: np.ndarray | None = None) -> np.ndarray:
        """(len(a), len(b)) route distances in metres (b defaults to a); inf where unreachable."""
        ca = self._node[self.cell(a)]
        cb = ca if b is None else self._node[self.cell(b)]
        uniq, inv = np.unique(ca, return_inverse=True)
        field = dijkstra(self.graph, directed=True, indices=uniq)  # the graph is symmetric: same distances, faster
        return field[:, cb][inv]

    def path(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Shortest path from a to b as (k, 2) cell centres; empty when b cannot be reached."""
        ca, cb = (int(self._node[self.cell(p)[0]]) for p in (a, b))
        dist, pred = dijkstra(self.graph, directed=True, indices=ca, return_predecessors=True)
        if not np.isfinite(dist[cb]):
            return np.zeros((0, 2))
        nodes = [cb]
        while nodes[-1] != ca:
            nodes.append(int(pred[nodes[-1]]))
        return self.cell_xy(self._cells[np.array(nodes[::-1])])

    def segment_free(self, p: np.ndarray, q: np.ndarray) -> bool:
        """Whether the straight segment p→q stays on free cells (sampled at a quarter cell)."""
        n = max(2, int(np.hypot(*(q - p)) / (self.res / 4)) + 1)
        pts = p[None, :] + np.linspace(0, 1, n)[:, None] * (q - p)[None, :]
        ny, nx = self.free.shape
        col = np.clip((pts[:, 0] / self.res).astype(int), 0, nx - 1)
        row = np.clip((pts[:, 1] / self.res).astype(int), 0, ny - 1)
        return bool(self.free[row, col].all())
