"""Habitat-Sim scenes (HM3D, Gibson, MP3D, Replica `.glb`): render a trajectory through the mesh with
our own renderer (pyrender; habitat-sim where installed is the optional backend for its own scenes).

The trajectory is a TUM file in habitat's frame (y up, −z forward): our x = x, y = −z, z = y, and
yaw = the agent's rotation about +y plus π/2.
"""

from __future__ import annotations

import math
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path

os.environ.setdefault("PYOPENGL_PLATFORM", "egl")

import cv2  # noqa: E402
import numpy as np  # noqa: E402

from topobench_sim.adapters.core import Format, ImportReport, Option, default_intrinsics, write_imported  # noqa: E402
from topobench_sim.adapters.interchange import _rows  # noqa: E402
from topobench_sim.errors import InputError  # noqa: E402
from topobench_sim.extras import require  # noqa: E402


def habitat_to_ours(xyz_h: np.ndarray, quat_h: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Positions and yaw in our z-up frame from habitat positions and (x, y, z, w) agent rotations."""
    from scipy.spatial.transform import Rotation

    xyz = np.stack([xyz_h[:, 0], -xyz_h[:, 2], xyz_h[:, 1]], axis=1)
    fwd = Rotation.from_quat(quat_h).apply([0.0, 0.0, -1.0])  # habitat forward is −z
    theta = np.arctan2(-fwd[:, 0], -fwd[:, 2])                 # rotation about +y
    return xyz, np.angle(np.exp(1j * (theta + math.pi / 2)))


def import_habitat(scene: Path, out: Path, *, poses: Path | None = None, width: int = 320, height: int = 240,
                   fov_deg: float = 90.0, renderer: str = "pyrender", force: bool = False, stride_m: float | None = None,
                   report: ImportReport | None = None, **_):
    """Render the TUM trajectory `poses` (default: `<scene>.traj.txt`) through the `.glb` scene, with
    our renderer (pyrender) or with habitat-sim itself (`renderer="habitat"`, where it is installed)."""
    require("sim", "topobench import habitat")
    scene = Path(scene)
    if not scene.is_file() or scene.suffix.lower() != ".glb":
        raise InputError(scene, "not a .glb scene file", "point at the scene's .glb")
    traj = Path(poses) if poses else scene.with_suffix(".traj.txt")
    a = _rows(traj, 8)
    xyz, yaw = habitat_to_ours(a[:, 1:4], a[:, 4:8])
    report = report or ImportReport(found=f"habitat scene {scene.name}, trajectory {traj.name}, rendered by {renderer}")
    intr = default_intrinsics(width, height, fov_deg)
    if renderer == "habitat":
        from topobench_sim.render.habitat_backend import habitat_simulator, render_habitat

        sim, habitat_sim = habitat_simulator(scene, width, height, fov_deg)
        images = render_habitat(sim, habitat_sim, a[:, 1:4], a[:, 4:8])
    elif renderer == "pyrender":
        images = _render_pyrender(scene, xyz, yaw, intr)
    else:
        raise InputError("--renderer", f"unknown renderer {renderer!r}", "use pyrender or habitat")
    with tempfile.TemporaryDirectory() as tmp:
        files = []
        for k, colour in enumerate(images):
            f = Path(tmp) / f"{k:06d}.png"
            cv2.imwrite(str(f), colour[:, :, ::-1])
            files.append(f)
        return write_imported(out, scene.stem, scene.stem, "rendered", f"habitat scene {scene.name}", "see dataset",
                              a[:, 0], files, xyz, yaw, intr, force=force, stride_m=stride_m, report=report)


def _render_pyrender(scene: Path, xyz: np.ndarray, yaw: np.ndarray, intr) -> Iterator[np.ndarray]:
    import pyrender
    import trimesh

    from topobench_sim.render.pyrender_backend import _offscreen, camera_pose

    try:
        mesh_scene = trimesh.load(str(scene), force="scene")
    except Exception as exc:  # trimesh raises many types for damaged files
        raise InputError(scene, f"unreadable glTF: {str(exc).splitlines()[0][:120]}") from None
    z_up = np.array([[1, 0, 0, 0], [0, 0, -1, 0], [0, 1, 0, 0], [0, 0, 0, 1]], float)  # y-up mesh → our z-up
    mesh_scene.apply_transform(z_up)
    pr = pyrender.Scene.from_trimesh_scene(mesh_scene, ambient_light=np.full(3, 0.6))
    cam = pr.add(pyrender.IntrinsicsCamera(intr.fx, intr.fy, intr.cx, intr.cy, znear=0.05, zfar=100.0))
    light = pr.add(pyrender.PointLight(intensity=6.0), name="lamp", pose=np.eye(4))
    ctx = _offscreen(intr.width, intr.height)
    for (x, y, z), th in zip(xyz, yaw):
        pose = camera_pose(x, y, z, th)
        pr.set_pose(cam, pose)
        pr.set_pose(light, pose)
        yield ctx.render(pr)[0]


FORMATS = (
    Format("habitat", import_habitat, "a habitat .glb scene and a TUM trajectory rendered through it",
           (Option("poses", "TUM trajectory in habitat's frame (default <scene>.traj.txt)", Path),
            Option("renderer", "render with our pyrender path or with habitat-sim itself (where installed)", str,
                   ("pyrender", "habitat")))),
)
