"""Renderers (DESIGN §4): `render(world, poses, camera)` → RGB (and depth); one context per process."""

from topobench_sim.render.base import CameraModel, Renderer, camera_model, get_renderer

__all__ = ["CameraModel", "Renderer", "camera_model", "get_renderer"]
