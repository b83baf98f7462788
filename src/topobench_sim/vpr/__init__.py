"""Place descriptors (DESIGN §4): the VPRModel protocol, ONNX models, classical descriptors, whitening, cache."""

from topobench_sim.vpr.model import VPRModel, l2_normalise
from topobench_sim.vpr.names import DEFAULT_MAPPING_MODEL, DEFAULT_MODEL
from topobench_sim.vpr.registry import available, get_model
from topobench_sim.vpr.whitening import Whitening, WhitenedModel, fit_whitening, load_whitening

__all__ = ["DEFAULT_MAPPING_MODEL", "DEFAULT_MODEL", "VPRModel", "Whitening", "WhitenedModel", "available", "fit_whitening", "get_model",
           "l2_normalise", "load_whitening"]
