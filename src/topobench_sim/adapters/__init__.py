"""Real datasets in their published layouts → our Traversal format (one module per format)."""

from __future__ import annotations

from typing import Callable


def importers() -> dict[str, Callable]:
    """Import function of every format, by the name `topobench import` takes."""
    from topobench_sim.adapters import field_datasets, habitat, interchange, rosbag

    return {"openloris": interchange.import_openloris, "robotcar": field_datasets.import_robotcar,
            "rawseeds": field_datasets.import_rawseeds, "rellis3d": field_datasets.import_rellis3d,
            "rover": field_datasets.import_rover, "habitat": habitat.import_habitat, "tum": interchange.import_tum,
            "kitti": interchange.import_kitti, "euroc": interchange.import_euroc, "rosbag": rosbag.import_rosbag,
            "folder": interchange.import_folder}


FORMATS = ("openloris", "robotcar", "rawseeds", "rellis3d", "rover", "habitat", "tum", "kitti", "euroc", "rosbag",
           "folder")
