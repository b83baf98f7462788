"""The built world: the one record that routes, rendering, export, maps and verification read."""

from __future__ import annotations

import fnmatch
from dataclasses import dataclass

import numpy as np

from topobench_sim.world.furniture import Element
from topobench_sim.world.geometry import Box
from topobench_sim.world.layouts import FloorPlan, Region
from topobench_sim.world.pieces import Piece
from topobench_sim.world.recipe import SceneRecipe

ROBOT_RADIUS = 0.25


@dataclass(frozen=True)
class World:
    """A built world. `free` is the walkable grid (RES metres a cell, row = y) for a robot of ROBOT_RADIUS."""

    recipe: SceneRecipe
    plan: FloorPlan
    materials: dict[str, object]
    region_materials: dict[str, dict[str, str]]
    structure: tuple[Box, ...]
    elements: tuple[Element, ...]
    lights: tuple[tuple[float, float, float], ...]
    free: np.ndarray
    libraries: tuple[tuple[str, str], ...] = ()  # (name, sha256) of the asset libraries the world uses
    outdoor: tuple[str, ...] = ()  # materials of the outdoors (sky, ground): lit by daylight alone

    def boxes(self, elements: tuple[Element, ...] | None = None) -> list[Box]:
        """Every box of the world (structure plus the given or the world's own elements)."""
        return list(self.structure) + [b for e in (self.elements if elements is None else elements) for b in e.boxes]

    def pieces(self, elements: tuple[Element, ...] | None = None) -> list[Piece]:
        """Every catalog model placed in the world (the given or the world's own elements)."""
        return [p for e in (self.elements if elements is None else elements) for p in e.pieces]

    def unmapped_regions(self) -> tuple[str, ...]:
        """Regions the recipe's `unmapped` patterns name: a wing that mapping traversals never enter,
        so that whole test sequences can run where the map has never been (novel places)."""
        return tuple(r.id for r in self.plan.regions if any(fnmatch.fnmatchcase(r.id, p) for p in self.recipe.unmapped))

    def region_at(self, x: float, y: float) -> Region | None:
        """The region containing a point."""
        for r in self.plan.regions:
            if r.x0 <= x < r.x1 and r.y0 <= y < r.y1:
                return r
        return None
