"""Real datasets in their published layouts → our Traversal format (one module per format).

Each adapter module lists its formats in `FORMATS`: the importer and the options `topobench import`
exposes for it (keyword arguments of the importer), so adding a format or an option touches one file.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Callable

from topobench_sim.adapters.core import Format, ImportReport, Option
from topobench_sim.errors import InputError

__all__ = ["Format", "Option", "formats", "import_traversal", "importers"]

MODULES = ("interchange", "field_datasets", "rosbag", "habitat")  # the adapter modules, in `--help` order


def formats() -> dict[str, Format]:
    """Every format by the name `topobench import` takes."""
    import importlib

    out: dict[str, Format] = {}
    for m in MODULES:
        for f in importlib.import_module(f"topobench_sim.adapters.{m}").FORMATS:
            out[f.name] = f
    return out


def importers() -> dict[str, Callable]:
    """Import function of every format."""
    return {name: f.importer for name, f in formats().items()}


def import_traversal(fmt: str, root: Path, out: Path, options: dict[str, Any], *, force: bool = False,
                     stride_m: float | None = None):
    """Import one traversal with the options the user set (None: the format's default); an option the
    format does not take is one line naming the format's options. Returns (traversal, report)."""
    spec = formats()[fmt]
    known = {o.name for o in spec.options}
    for name, value in options.items():
        if value is not None and name not in known:
            flags = ", ".join(o.flag for o in spec.options) or "none besides --stride-m"
            raise InputError("--" + name.replace("_", "-"), f"is not an option of the {fmt} format", f"{fmt} takes: {flags}")
    kwargs = {k: v for k, v in options.items() if v is not None and k in known}
    report = ImportReport()
    trav = spec.importer(root, out, force=force, stride_m=stride_m, report=report, **kwargs)
    return trav, report
