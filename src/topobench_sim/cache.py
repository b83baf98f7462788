"""Where the project keeps what it builds or downloads once per machine: $TOPOBENCH_CACHE, else
~/.cache/topobench-sim (built VPR models, descriptors computed outside a split, asset libraries)."""

from __future__ import annotations

import os
from pathlib import Path


def cache_dir() -> Path:
    """The per-machine cache folder."""
    return Path(os.environ.get("TOPOBENCH_CACHE", Path.home() / ".cache" / "topobench-sim"))
