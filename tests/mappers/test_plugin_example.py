"""The example plug-in of docs/examples follows the protocol and sweeps in one pass."""

import importlib.util
from pathlib import Path

import numpy as np

from topobench_sim.mappers import Mapper, default_taus

from .conftest import make_view

EXAMPLE = Path(__file__).resolve().parents[2] / "docs" / "examples" / "nearest_mapper.py"


def test_example_plugin_runs_and_matches_per_tau():
    spec = importlib.util.spec_from_file_location("nearest_mapper", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    mapper = module.RatioTest()
    assert isinstance(mapper, Mapper)
    rng = np.random.default_rng(0)
    m = rng.normal(size=(40, 16))
    view = make_view(m, m[10:20] + 0.3 * rng.normal(size=(10, 16)))
    taus = default_taus(mapper, 21)
    full = mapper.run(view, taus).pred
    assert full.tolist() == [mapper.run(view, np.array([t])).pred[0] for t in taus]
    assert full[0] == 19
