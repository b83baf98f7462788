"""Buildings of several storeys built to one plan around a core (world/core.py): every floor
finished from the same schedule, each above the ground floor a copy of it at its own fidelity (the
twin machinery over all its regions), stacked `storey_height_m` apart; and the lift car with its
doors shut, the same car on every floor.

Region ids of a building of several storeys carry their storey, `s<k>/<region>` (k = 0 is the
ground floor): `unmapped` patterns, tours and routes use them. A one-storey world keeps its plain
ids, and is built exactly as before."""

from __future__ import annotations

import fnmatch
from dataclasses import dataclass

import numpy as np

from topobench_sim.errors import InputError
from topobench_sim.world.core import LIFT_ID, NOT_TOURED, split_storey_id, storey_id  # noqa: F401
from topobench_sim.world.layouts import FloorPlan
from topobench_sim.world.plan_checks import check_unmapped_ids
from topobench_sim.world.recipe import SceneRecipe
from topobench_sim.world.record import World


@dataclass(frozen=True)
class Building:
    """A world of one or more storeys. `storeys[k]` is floor k as a one-storey World (its own plan
    coordinates, z = 0 at its floor); `car` the lift car with its doors shut (None for one storey)."""

    recipe: SceneRecipe
    storeys: tuple[World, ...]
    car: World | None = None

    @property
    def multi(self) -> bool:  # noqa: D102
        return len(self.storeys) > 1

    @property
    def plan(self) -> FloorPlan:
        """The plan every storey is built to."""
        return self.storeys[0].plan

    def base_z(self, k: int) -> float:
        """Height of storey k's floor above the ground floor's."""
        return k * self.recipe.storey_height_m

    def region_ids(self, toured: bool = False) -> list[str]:
        """Every region's building-wide id, storey by storey (`toured`: only those a tour visits, not
        the lift car or the stair)."""
        regions = [r for r in self.plan.regions if not (toured and r.kind in NOT_TOURED)]
        if not self.multi:
            return [r.id for r in regions]
        return [storey_id(k, r.id) for k in range(len(self.storeys)) for r in regions]

    def unmapped_regions(self) -> tuple[str, ...]:
        """Regions the recipe's `unmapped` patterns name (building-wide ids)."""
        if not self.multi:
            return self.storeys[0].unmapped_regions()
        return tuple(r for r in self.region_ids() if any(fnmatch.fnmatchcase(r, p) for p in self.recipe.unmapped))

    def locate(self, token: str) -> tuple[int, str]:
        """(storey, region id or 'x,y' point) of a waypoint token."""
        if not self.multi:
            return 0, token
        parts = split_storey_id(token)
        if parts is None or parts[0] >= len(self.storeys):
            raise InputError(token, "not a waypoint of this building",
                             f"name a storey's region, s0/… to s{len(self.storeys) - 1}/… (or s<k>/x,y)")
        return parts

    def centre(self, token: str) -> tuple[int, np.ndarray]:
        """(storey, centre x, y) of a region by its building-wide id."""
        k, rid = self.locate(token)
        return k, np.array(self.plan.region(rid).center)

    def lift_xy(self) -> np.ndarray:
        """Where the lift car's floor centre is (the same on every storey)."""
        return np.array(self.plan.region(LIFT_ID).center)

    def lift_mask(self) -> np.ndarray:
        """The plan's grid cells the lift car covers (the same on every storey)."""
        return self.plan.labels() == [r.id for r in self.plan.regions].index(LIFT_ID)


def build_building(recipe: SceneRecipe) -> Building:
    """The building a recipe describes: one storey (exactly `build_world`'s world) or several."""
    from topobench_sim.world.build import build_world

    if recipe.storeys == 1:
        return Building(recipe, (build_world(recipe),))
    if recipe.style == "catalog":
        from topobench_sim.world.catalog import catalog_storeys

        floors, car = catalog_storeys(recipe)
    else:
        from topobench_sim.world.build import procedural_storeys

        floors, car = procedural_storeys(recipe)
    building = Building(recipe, tuple(floors), car)
    check_unmapped_ids(building.region_ids(), recipe.unmapped, recipe.name)
    return building


def storey_grid(building: Building, cameras: tuple[float, ...] = ()):
    """What the building's route oracle is made from (world/storey_geodesic.py): for one storey its
    walkable grid, for several every storey's grid, the camera's level on each, the lift's cells, and
    the offsets of other `cameras` (mounting heights in metres: a test platform's) from the scene camera's."""
    from topobench_sim.world.storey_geodesic import StoreyGrid

    if not building.multi:
        return building.storeys[0].free
    lift = building.lift_mask()
    cam = building.recipe.camera.height_m
    offsets = tuple(sorted({float(h) - cam for h in cameras if float(h) != cam}))
    return StoreyGrid(tuple(w.free for w in building.storeys),
                      tuple(building.base_z(k) + cam for k in range(len(building.storeys))), lift, offsets)


def building_oracle(building: Building, cameras: tuple[float, ...] = ()):
    """The route oracle of a building: GeodesicOracle for one storey, StoreyOracle for several (other
    cameras' mounting heights as for `storey_grid`)."""
    from topobench_sim.world.storey_geodesic import route_oracle

    return route_oracle(storey_grid(building, cameras))
