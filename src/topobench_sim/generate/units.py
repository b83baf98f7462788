"""Render units: one traversal of one world variant, run in this process or a worker process."""

from __future__ import annotations

import math
import zlib
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from topobench_sim.executor import Executor, run_tasks
from topobench_sim.generate.recipe import ConditionSpec
from topobench_sim.routes.motion import TestMotion
from topobench_sim.world import GeodesicOracle, SceneRecipe, TwinSpec, build_world, load_recipe


@dataclass(frozen=True)
class RenderUnit:
    """Everything a worker needs to render one traversal; equal units give equal bytes. `motion`: how
    the tour is driven (a test tour, routes/motion.py), None along the planned line (the map's way)."""

    scene: str
    world_seed: int
    fidelity_mode: str
    waypoints: tuple[str, ...]
    condition: ConditionSpec
    condition_seed: int
    route_seed: int
    spacing: float
    out: str
    motion: TestMotion | None = None


def variant_recipe(scene: SceneRecipe, world_seed: int, fidelity_mode: str) -> SceneRecipe:
    """A world variant: another seed, and twins (and the storeys above the ground floor, copies of it)
    as they are, all exact ('raise') or half as faithful ('lower')."""
    def fid(f: float) -> float:
        return 1.0 if fidelity_mode == "raise" else max(0.0, f - 0.5) if fidelity_mode == "lower" else f
    return replace(scene, seed=world_seed, twins=tuple(TwinSpec(t.source, t.target, fid(t.fidelity)) for t in scene.twins),
                   storey_fidelity=tuple(fid(f) for f in scene.storey_fidelity))


WORLD_SEED_STRIDE = 100003  # world k of a scene; far from the round (101 r) and training offsets


def environment(scene: SceneRecipe, r: int, k: int, fidelity_mode: str) -> tuple[str, SceneRecipe]:
    """The name and world recipe of world k of a scene in generation round r (twins per the round's
    mode): the one rule generation builds its worlds by and `verify` rebuilds them by."""
    name = scene.name + (f"-w{k}" if k else "") + (f"-v{r}" if r else "")
    return name, variant_recipe(scene, scene.seed + 101 * r + WORLD_SEED_STRIDE * k, fidelity_mode)


def tour(world, oracle: GeodesicOracle, regions: list[str], start: str) -> tuple[str, ...]:
    """Visit every region in `regions` once, always going to the nearest unvisited one next (one
    storey; a building's tours are routes/storeys.py `storey_tour`)."""
    centres = np.array([world.plan.region(r).center for r in regions])
    dist = oracle.distances(centres)
    order = [regions.index(start)]
    left = set(range(len(regions))) - set(order)
    while left:
        here = order[-1]
        nxt = min(left, key=lambda j: (dist[here, j], j))
        if not math.isfinite(dist[here, nxt]):
            break
        order.append(nxt)
        left.remove(nxt)
    return tuple(regions[i] for i in order)


def unit_route(world, unit: RenderUnit):
    """The route a unit renders in its (one-storey) world: keyframed along the planned line every
    `spacing` metres (a mapping tour), or driven by the unit's motion (a test tour). A building's is
    routes/storeys.py `plan_storey_route`, with the same motion."""
    from topobench_sim.routes import RouteSpec, plan_route
    from topobench_sim.routes.motion import drive_route

    spec = RouteSpec(unit.waypoints, unit.spacing, seed=unit.route_seed)
    oracle = GeodesicOracle(world.free)
    return plan_route(world, oracle, spec) if unit.motion is None else drive_route(world, oracle, spec, unit.motion)


def run_unit(unit: RenderUnit) -> str:
    """Render and write one traversal unless a complete one is already there (resume)."""
    from topobench_sim.render.traversal import write_rendered_traversal

    out = Path(unit.out)
    if (out / "frames.csv").is_file():
        return str(out)
    recipe = variant_recipe(load_recipe(Path(unit.scene)), unit.world_seed, unit.fidelity_mode)
    sensor_seed = zlib.crc32(f"{unit.world_seed}/{unit.route_seed}/{unit.condition_seed}".encode())
    condition = unit.condition.condition(unit.condition_seed)
    if recipe.storeys > 1:  # through the building's floors, riding its lift
        from topobench_sim.render.storeys import write_storey_traversal
        from topobench_sim.routes import RouteSpec
        from topobench_sim.routes.storeys import plan_storey_route
        from topobench_sim.world.storeys import build_building

        building = build_building(recipe)
        spec = RouteSpec(unit.waypoints, unit.spacing, seed=unit.route_seed)
        write_storey_traversal(building, plan_storey_route(building, spec, unit.motion), condition, out, seed=sensor_seed)
        return str(out)
    world = build_world(recipe)
    write_rendered_traversal(world, unit_route(world, unit), condition, out, seed=sensor_seed)
    return str(out)


def run_units(units: list[RenderUnit], executor: Executor = Executor(), progress: bool = True,
              label: str = "render", on_done: Callable[[int], None] | None = None) -> list[str]:
    """Render the units not yet on disk, on the executor; their folders in unit order. `on_done(i)` runs
    in this process as unit i is written (units found on disk are not announced), while others render."""
    todo = [i for i, u in enumerate(units) if not (Path(u.out) / "frames.csv").is_file()]
    run_tasks(run_unit, [units[i] for i in todo], executor, label=label, unit="traversal", progress=progress,
              on_result=None if on_done is None else lambda j, _: on_done(todo[j]))
    return [u.out for u in units]
