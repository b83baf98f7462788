"""Offscreen rendering with pyrender on EGL: Mesa on the CPU, or a GPU where there is one."""

from __future__ import annotations

import math
import os

os.environ.setdefault("PYOPENGL_PLATFORM", "egl")

import numpy as np  # noqa: E402

from topobench_sim.errors import InputError  # noqa: E402
from topobench_sim.render.base import CameraModel  # noqa: E402
from topobench_sim.world.build import World, clutter_material  # noqa: E402
from topobench_sim.world.conditions import Condition, apply_condition  # noqa: E402
from topobench_sim.world.geometry import merge_by_material  # noqa: E402
from topobench_sim.world.textures import make_texture  # noqa: E402

MAX_LAMPS = 4  # pyrender's shaders take at most four point lights
_CONTEXTS: dict[tuple[int, int], object] = {}


def _offscreen(width: int, height: int):
    """One offscreen context per image size per process, reused."""
    import pyrender

    key = (width, height)
    if key not in _CONTEXTS:
        try:
            _CONTEXTS[key] = pyrender.OffscreenRenderer(width, height)
        except Exception as exc:  # EGL/Mesa problems surface as assorted types
            raise InputError("EGL", f"cannot create an offscreen OpenGL context: {str(exc).splitlines()[0][:160]}",
                             "install libegl1 libegl-mesa0 libgl1-mesa-dri (make setup does it)") from None
    return _CONTEXTS[key]


def _ordered_scene_class():
    """pyrender keeps lights in sets, so the order in which the shader sums them (and so the last
    bit of a pixel) would change from process to process; this scene hands them over by name."""
    import pyrender

    class OrderedLightScene(pyrender.Scene):
        @property
        def light_nodes(self):  # noqa: D102
            return sorted(super().light_nodes, key=lambda n: n.name or "")

    return OrderedLightScene


def camera_pose(x: float, y: float, z: float, yaw: float) -> np.ndarray:
    """OpenGL camera pose (looks along −z, y up) for a robot camera at (x, y, z) heading `yaw` in a z-up world."""
    c, s = math.cos(yaw), math.sin(yaw)
    pose = np.eye(4)
    pose[:3, 0] = (s, -c, 0.0)   # camera x: to the right
    pose[:3, 1] = (0.0, 0.0, 1.0)  # camera y: up
    pose[:3, 2] = (-c, -s, 0.0)  # camera z: backwards
    pose[:3, 3] = (x, y, z)
    return pose


class PyrenderRenderer:
    """Builds the pyrender scene of a world under a condition once; renders any number of poses."""

    name = "pyrender"

    def __init__(self, world: World, condition: Condition, camera: CameraModel) -> None:
        import pyrender

        self.world, self.condition, self.camera = world, condition, camera
        light = condition.resolved_lighting()
        self.scene = _ordered_scene_class()(ambient_light=np.array(light.ambient), bg_color=np.zeros(4))
        elements = apply_condition(world.elements, condition, world.plan.regions, clutter_material())
        primitives = []
        for name, batch in merge_by_material(world.boxes(elements)).items():
            tex = pyrender.Texture(source=make_texture(world.materials[name]), source_channels="RGB")
            mat = pyrender.MetallicRoughnessMaterial(baseColorTexture=tex, metallicFactor=0.0, roughnessFactor=0.85)
            primitives.append(pyrender.Primitive(positions=batch.positions, normals=batch.normals,
                                                 texcoord_0=batch.uvs, indices=batch.faces, material=mat))
        self.scene.add(pyrender.Mesh(primitives))
        if light.sun_intensity > 0:
            az, el = math.radians(light.sun_azimuth_deg), math.radians(light.sun_elevation_deg)
            direction = -np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)])
            z = -direction  # a directional light shines along its node's −z
            x = np.cross([0.0, 0.0, 1.0], z) if abs(z[2]) < 0.999 else np.array([1.0, 0.0, 0.0])
            x /= np.linalg.norm(x)
            pose = np.eye(4)
            pose[:3, 0], pose[:3, 1], pose[:3, 2] = x, np.cross(z, x), z
            self.scene.add(pyrender.DirectionalLight(color=np.array(light.sun_colour), intensity=light.sun_intensity),
                           name="sun", pose=pose)
        self.lamps = []
        if light.lamp_intensity > 0:
            for i in range(min(MAX_LAMPS, len(world.lights))):
                node = self.scene.add(pyrender.PointLight(color=np.array(light.lamp_colour),
                                                          intensity=light.lamp_intensity), name=f"lamp-{i}", pose=np.eye(4))
                self.lamps.append(node)
        k = camera.intrinsics
        self.cam_node = self.scene.add(pyrender.IntrinsicsCamera(k.fx, k.fy, k.cx, k.cy, znear=0.05, zfar=80.0))
        self._lights = np.array(world.lights)

    def _place_lamps(self, x: float, y: float) -> None:
        if not self.lamps:
            return
        d = np.hypot(self._lights[:, 0] - x, self._lights[:, 1] - y)
        for node, idx in zip(self.lamps, np.argsort(d, kind="stable")):
            pose = np.eye(4)
            pose[:3, 3] = self._lights[idx]
            self.scene.set_pose(node, pose)

    def render(self, poses: np.ndarray, depth: bool = False):
        """RGB uint8 images (and float32 depth in metres when `depth`) for (n, 4) poses x, y, z, yaw."""
        k = self.camera.intrinsics
        ctx = _offscreen(k.width, k.height)
        colours, depths = [], []
        for x, y, z, yaw in np.asarray(poses, dtype=float):
            self._place_lamps(x, y)
            self.scene.set_pose(self.cam_node, camera_pose(x, y, z, yaw))
            colour, dep = ctx.render(self.scene)
            colours.append(np.ascontiguousarray(colour[:, :, :3]))
            depths.append(dep.astype(np.float32))
        return (colours, depths) if depth else colours
