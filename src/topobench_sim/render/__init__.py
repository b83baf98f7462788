"""Renderers (DESIGN §4): `render(world, poses, camera)` → RGB (and depth); one context per process.

The names below are loaded on first use, so that the lens and camera models (render.lens,
render.camera: numpy only) can be imported by the scene recipes without the rendering stack."""

from __future__ import annotations

import importlib
from typing import Any

_WHERE = {"RENDERERS": "backends", "get_renderer": "backends", "CameraModel": "base", "Renderer": "base",
          "camera_model": "base"}

__all__ = ["RENDERERS", "CameraModel", "Renderer", "camera_model", "get_renderer"]


def __getattr__(name: str) -> Any:
    if name not in _WHERE:
        raise AttributeError(f"module 'topobench_sim.render' has no attribute {name!r}")
    return getattr(importlib.import_module(f"topobench_sim.render.{_WHERE[name]}"), name)
