"""Twins and twin suites on a floor plan: which regions a twin names, and the rigid move that
carries each source region onto its target (a suite moves as one unit). Pure plan geometry,
checked when a recipe is read and again when its world is built."""

from __future__ import annotations

import math
from typing import Callable

from topobench_sim.errors import InputError
from topobench_sim.world.layouts import FloorPlan, Region


def twin_transform(src: Region, dst: Region, recipe_name: str, i: int, turned: bool | None = None):
    """The move that carries region `src` onto `dst` (a function of a Box): a translation when their
    doors face the same way, a half turn about `src`'s centre and a translation when they face
    opposite ways. `turned` imposes the choice (a suite moves all its regions alike)."""
    _same_size(src, dst, recipe_name, i)
    (sx, sy), (tx, ty) = src.center, dst.center
    if turned is None:
        turned = _turned(src, dst, recipe_name, i)
    if not turned:
        return lambda b: b.moved(tx - sx, ty - sy)
    return lambda b: b.moved(tx - sx, ty - sy, math.pi, pivot=(sx, sy))


OPPOSITE = {"N": "S", "S": "N", "E": "W", "W": "E"}


def _same_size(src: Region, dst: Region, recipe_name: str, i: int) -> None:
    """A twin's regions have the same size (within 5 cm), or one line says they differ."""
    if abs(src.width - dst.width) > 0.05 or abs(src.depth - dst.depth) > 0.05:
        raise InputError(recipe_name, f"twins[{i}]: {src.id} is {src.width:.2f}×{src.depth:.2f} m but {dst.id} is "
                         f"{dst.width:.2f}×{dst.depth:.2f} m", "twin regions must have the same size")


def _turned(src: Region, dst: Region, recipe_name: str, i: int) -> bool:
    """Whether a twin is its source turned half a turn (doors facing opposite ways)."""
    if src.door_side == dst.door_side:
        return False
    if OPPOSITE.get(src.door_side) == dst.door_side:
        return True
    raise InputError(recipe_name, f"twins[{i}]: doors of {src.id} and {dst.id} are on unrelated walls",
                     "pick regions whose doors face the same or opposite ways")


def twin_regions(plan: FloorPlan, twin, i: int, file: str) -> list[tuple[Region, Region]]:
    """The (source, target) regions of a twin or a twin suite; a name the plan lacks is one line."""
    ids = {r.id for r in plan.regions}
    out = []
    for k, pair in enumerate(twin.pairs):
        for key, name in zip(("source", "target"), pair):
            if name not in ids:
                where = f"twins[{i}].{key}" if len(twin.pairs) == 1 else f"twins[{i}].{key}[{k}]"
                raise InputError(file, f"{where}: no region {name!r}", f"regions are {', '.join(sorted(ids))}")
        out.append((plan.region(pair[0]), plan.region(pair[1])))
    return out


def suite_transforms(plan: FloorPlan, twin, i: int, file: str) -> tuple[list[tuple[Region, Region, Callable]], bool]:
    """Each (source, target, move) of a twin, and whether it is turned half a turn. A suite moves as
    one unit: every region the same rigid move (decided by the regions with doors; a translation
    when none has one), each target where that move puts its source — else one line saying which."""
    pairs = twin_regions(plan, twin, i, file)
    if len(pairs) == 1:
        src, dst = pairs[0]
        return [(src, dst, twin_transform(src, dst, file, i))], _turned(src, dst, file, i)
    for a, b in pairs:
        _same_size(a, b, file, i)
    doors = [(a, b) for a, b in pairs if a.door_side or b.door_side]
    flags = {_turned(a, b, file, i) for a, b in doors}
    if len(flags) > 1:
        raise InputError(file, f"twins[{i}]: the suite turns some regions and not others",
                         "a suite is copied as one unit: its doors all keep their direction or all reverse it")
    turned = bool(flags and flags.pop())
    (s0, t0) = pairs[0]
    out = []
    for src, dst in pairs:
        move = twin_transform(src, dst, file, i, turned)
        # the first pair's move must carry this source onto its target
        (sx, sy), (tx, ty), (ax, ay), (bx, by) = src.center, dst.center, s0.center, t0.center
        px, py = (bx - (sx - ax), by - (sy - ay)) if turned else (bx + sx - ax, by + sy - ay)
        if abs(px - tx) > 0.05 or abs(py - ty) > 0.05:
            raise InputError(file, f"twins[{i}]: the suite puts {src.id}'s copy at ({px:.2f}, {py:.2f}), not at {dst.id} "
                             f"({tx:.2f}, {ty:.2f})", "a suite is copied as one unit: list target regions in the "
                             "arrangement of the source regions")
        out.append((src, dst, move))
    return out, turned
