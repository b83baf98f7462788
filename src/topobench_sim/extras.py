"""Optional parts of the install (pyproject.toml extras): a stage that needs one says so in one line."""

from __future__ import annotations

import importlib.util

from topobench_sim.errors import InputError

EXTRAS: dict[str, tuple[str, ...]] = {
    "sim": ("trimesh", "pyrender", "embreex", "fast_simplification"),  # building, rendering, exporting worlds
    "viz": ("rerun",),                # Rerun recordings
    "ros": ("rosbags",),              # ROS bags
    "ray": ("ray",),                  # the Ray executor
}


def require(extra: str, what: str) -> None:
    """Refuse `what` with one line naming the extra to install when its modules are missing."""
    missing = [m for m in EXTRAS[extra] if importlib.util.find_spec(m) is None]
    if missing:
        raise InputError(what, f"needs the '{extra}' extra ({', '.join(missing)} not installed)",
                         f"pip install 'topobench-sim[{extra}]'")
