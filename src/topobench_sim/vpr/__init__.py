"""Place descriptors (DESIGN §4): the VPRModel protocol, ONNX models, classical descriptors, whitening, cache.

The names below are loaded on first use, so that a command needing only the model names (`vpr.names`)
does not pay for scipy and onnxruntime at start-up."""

from __future__ import annotations

import importlib
from typing import Any

_WHERE = {"VPRModel": "model", "l2_normalise": "model", "DEFAULT_MAPPING_MODEL": "names", "DEFAULT_MODEL": "names",
          "available": "registry", "get_model": "registry", "Whitening": "whitening", "WhitenedModel": "whitening",
          "fit_whitening": "whitening", "load_whitening": "whitening"}

__all__ = ["DEFAULT_MAPPING_MODEL", "DEFAULT_MODEL", "VPRModel", "Whitening", "WhitenedModel", "available", "fit_whitening",
           "get_model", "l2_normalise", "load_whitening"]


def __getattr__(name: str) -> Any:
    if name not in _WHERE:
        raise AttributeError(f"module 'topobench_sim.vpr' has no attribute {name!r}")
    return getattr(importlib.import_module(f"topobench_sim.vpr.{_WHERE[name]}"), name)
