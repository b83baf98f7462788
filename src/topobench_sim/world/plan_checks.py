"""What a recipe says about its floor plan, checked when the recipe is read, so that a mistake is
one line naming the file: the core fits its room, every twin names regions that fit each other,
every `unmapped` pattern names a region (building-wide ids `s<k>/<region>` for several storeys)."""

from __future__ import annotations

import fnmatch
from pathlib import Path

import numpy as np

from topobench_sim.errors import InputError
from topobench_sim.world.core import storey_id, with_core
from topobench_sim.world.layouts import LAYOUT_GENERATORS
from topobench_sim.world.twins import suite_transforms


def check_unmapped_ids(ids: list[str], patterns: tuple[str, ...], file: str) -> None:
    """Each `unmapped` pattern names a region, and something is left to map."""
    for p in patterns:
        if not fnmatch.filter(ids, p):
            raise InputError(file, f"field 'unmapped': {p!r} names no region",
                             f"regions are {', '.join(ids[:12])}{', …' if len(ids) > 12 else ''}")
    if all(any(fnmatch.fnmatchcase(i, p) for p in patterns) for i in ids):
        raise InputError(file, "field 'unmapped': every region is unmapped", "leave a part of the world to map")


def check_plan(recipe, path: str | Path) -> None:
    """What a SceneRecipe says about its plan holds, checked when it is read (so the line names the file):
    the core fits its room, every twin names regions of the plan that fit each other (a suite moving
    as one), every `unmapped` pattern names a region (building-wide ids for several storeys)."""
    file = str(path)
    plan = LAYOUT_GENERATORS[recipe.layout](recipe.size, recipe.rooms, np.random.default_rng(recipe.seed))
    if recipe.storeys > 1:
        plan = with_core(plan, recipe.core, file)
    for i, twin in enumerate(recipe.twins):
        suite_transforms(plan, twin, i, file)
    ids = [r.id for r in plan.regions]
    if recipe.storeys > 1:
        ids = [storey_id(k, rid) for k in range(recipe.storeys) for rid in ids]
    check_unmapped_ids(ids, recipe.unmapped, file)
