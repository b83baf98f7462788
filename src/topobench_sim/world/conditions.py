"""Appearance conditions of a traversal: lighting ("time of day"), moved objects, added clutter."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from topobench_sim.world.furniture import Element
from topobench_sim.world.geometry import Box


@dataclass(frozen=True)
class Lighting:
    """Ambient colour, a sun (directional) and ceiling lamps (point lights)."""

    ambient: tuple[float, float, float]
    sun_colour: tuple[float, float, float]
    sun_intensity: float
    sun_azimuth_deg: float
    sun_elevation_deg: float
    lamp_colour: tuple[float, float, float]
    lamp_intensity: float


LIGHTING_PRESETS: dict[str, Lighting] = {
    "day": Lighting((0.42, 0.42, 0.42), (1.0, 0.98, 0.92), 2.6, 35.0, 40.0, (1.0, 0.97, 0.9), 3.0),
    "dusk": Lighting((0.22, 0.17, 0.14), (1.0, 0.62, 0.35), 1.6, 250.0, 12.0, (1.0, 0.8, 0.55), 6.0),
    "night": Lighting((0.05, 0.06, 0.09), (0.5, 0.6, 1.0), 0.15, 0.0, 60.0, (0.9, 0.92, 1.0), 9.0),
}


@dataclass(frozen=True)
class Condition:
    """How a traversal's world looks: a lighting preset scaled and tinted, a share of movable
    objects shifted, a number of clutter boxes added. `strength` ∈ [0, 1] scales the changes."""

    lighting: str = "day"
    intensity: float = 1.0
    tint: tuple[float, float, float] = (1.0, 1.0, 1.0)
    moved: float = 0.0
    clutter: int = 0
    seed: int = 0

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
        return "-".join(parts)

    def resolved_lighting(self) -> Lighting:
        """The preset with intensity and tint applied."""
        base = LIGHTING_PRESETS[self.lighting]
        t = np.array(self.tint)
        k = self.intensity
        return Lighting(tuple(np.clip(np.array(base.ambient) * t * k, 0, 1)), tuple(np.array(base.sun_colour) * t),
                        base.sun_intensity * k, base.sun_azimuth_deg, base.sun_elevation_deg,
                        tuple(np.array(base.lamp_colour) * t), base.lamp_intensity * k)


def apply_condition(elements: tuple[Element, ...], condition: Condition, regions, clutter_material: str) -> tuple[Element, ...]:
    """Elements as this condition shows them: some shifted along their wall, clutter added."""
    rng = np.random.default_rng([condition.seed, 7])
    out = []
    for e in elements:
        if e.movable and condition.moved > 0 and rng.random() < condition.moved:
            yaw = e.boxes[0].yaw
            shift = float(rng.uniform(0.2, 0.4)) * (1 if rng.random() < 0.5 else -1)
            dx, dy = shift * math.cos(yaw), shift * math.sin(yaw)
            e = Element(e.id, e.region, e.kind, tuple(b.moved(dx, dy) for b in e.boxes), e.movable)
        out.append(e)
    regions = [r for r in regions if r.width > 2 and r.depth > 2]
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
