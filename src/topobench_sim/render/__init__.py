"""Renderers (DESIGN §4): `render(world, poses, camera)` → RGB (and depth); one context per process."""

from topobench_sim.render.backends import RENDERERS, get_renderer
from topobench_sim.render.base import CameraModel, Renderer, camera_model

__all__ = ["RENDERERS", "CameraModel", "Renderer", "camera_model", "get_renderer"]
