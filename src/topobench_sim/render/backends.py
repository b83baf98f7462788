"""The rendering backends by name (the backends import `render.base`, never this module)."""

from __future__ import annotations

from topobench_sim.errors import InputError
from topobench_sim.render.base import CameraModel

RENDERERS = ("pyrender", "habitat")  # backends by name; the first is the default


def get_renderer(backend: str, world, condition, camera: CameraModel, route_xy=None):
    """A renderer by backend name: 'pyrender' (default, EGL offscreen) or 'habitat' (if installed).
    `route_xy`: where the robot will go (a condition's people stand beside it)."""
    if backend == "pyrender":
        from topobench_sim.render.pyrender_backend import PyrenderRenderer

        return PyrenderRenderer(world, condition, camera, route_xy=route_xy)
    if backend == "habitat":
        from topobench_sim.render.habitat_backend import HabitatRenderer

        return HabitatRenderer(world, condition, camera)
    raise InputError(backend, "unknown renderer", f"use one of {', '.join(RENDERERS)}")
