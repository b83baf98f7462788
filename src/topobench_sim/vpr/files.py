"""Where model files come from: data files inside installed packages (weights shipped on PyPI) and
the cache where built models and descriptors computed outside a split live."""

from __future__ import annotations

import importlib.util
from pathlib import Path

from topobench_sim.cache import cache_dir  # noqa: F401  (where built models live)
from topobench_sim.errors import InputError


def package_file(package: str, rel: str, install: str) -> Path:
    """A data file inside an installed package, found without importing the package."""
    spec = importlib.util.find_spec(package)
    if spec is None or not spec.submodule_search_locations:
        raise InputError(package, "package is not installed", install)
    path = Path(list(spec.submodule_search_locations)[0]) / rel
    if not path.is_file():
        raise InputError(path, f"file missing from the installed {package}", f"reinstall it: {install}")
    return path
