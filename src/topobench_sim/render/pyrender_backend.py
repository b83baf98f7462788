"""Offscreen rendering with pyrender on EGL: Mesa on the CPU, or a GPU where there is one.

A world draws in one call per texture-atlas page (render/atlas.py), not one per material: pyrender
spends most of a frame binding uniforms per primitive, so hundreds of materials meant hundreds of
draw calls. `batching="per-material"` keeps the previous path (one primitive and texture per
material) as the reference the atlas is tested and benchmarked against.
"""

from __future__ import annotations

import math
import os
from collections import OrderedDict
from functools import lru_cache
from typing import Literal

os.environ.setdefault("PYOPENGL_PLATFORM", "egl")

import numpy as np  # noqa: E402

import topobench_sim.exact as exact  # noqa: E402
from topobench_sim.errors import InputError  # noqa: E402
from topobench_sim.render.atlas import MAX_LEVEL, AtlasPage, pack_atlas, page_batches, patch_mesh_frag  # noqa: E402
from topobench_sim.render.base import CameraModel  # noqa: E402
from topobench_sim.render.surfaces import Surfaces, surfaces  # noqa: E402
from topobench_sim.world.conditions import Condition  # noqa: E402
from topobench_sim.world.materials import material_images  # noqa: E402
from topobench_sim.world.record import World  # noqa: E402

MAX_LAMPS = 4  # pyrender's shaders take at most four point lights
WALL_REACH = 2.6  # metres up to the ceiling, for culling views that look up
ROUGHNESS = 0.85
Batching = Literal["atlas", "per-material"]
_CONTEXTS: dict[tuple[int, int, bool], object] = {}
_PAGES: OrderedDict[tuple, list] = OrderedDict()  # atlas pages of recent worlds' materials
_TEXTURES: OrderedDict[tuple, list] = OrderedDict()  # their pyrender textures, per context
_KEPT = 2


def _offscreen(width: int, height: int, atlas_shader: bool = False):
    """One offscreen context per image size (and shader set) per process, reused. Worlds render in
    contexts whose mesh shader can sample the atlas; other scenes (imported glTF) get pyrender's own."""
    import pyrender

    key = (width, height, atlas_shader)
    if key not in _CONTEXTS:
        try:
            ctx = pyrender.OffscreenRenderer(width, height)
        except Exception as exc:  # EGL/Mesa problems surface as assorted types
            raise InputError("EGL", f"cannot create an offscreen OpenGL context: {str(exc).splitlines()[0][:160]}",
                             "install libegl1 libegl-mesa0 libgl1-mesa-dri (make setup does it)") from None
        if atlas_shader:
            ctx._renderer._program_cache = _atlas_program_cache_class()()  # pyrender has no public hook for this
            ctx._renderer._read_main_framebuffer = _colour_reader(ctx._renderer)
            ctx._renderer._sorted_mesh_nodes = _near_first
            ctx._renderer._get_camera_matrices = _exact_view(ctx._renderer)
        _CONTEXTS[key] = ctx
    return _CONTEXTS[key]


def _near_first(scene):
    """Opaque meshes nearest first (pyrender draws them farthest first): hidden fragments then fail
    the depth test before they are shaded. Ties keep the order the meshes were added in."""
    cam = scene.get_pose(scene.main_camera_node)[:3, 3]
    centre = {n: getattr(n, "centre", n.translation) for n in scene.mesh_nodes}
    nodes = sorted(scene.mesh_nodes, key=lambda n: (n.mesh.is_transparent, exact.norm(centre[n] - cam),
                                                    getattr(n, "order", 0)))
    return nodes


def _exact_view(renderer):
    """pyrender's view and projection matrices, the view inverted from the pose the camera was given
    (`exact_pose`) rather than from pyrender's copy of it, which goes through a quaternion
    (`np.linalg.eigh`) and back, then `np.linalg.inv`: LAPACK and BLAS kernels chosen per processor."""
    fallback = renderer._get_camera_matrices

    def matrices(scene):
        node = scene.main_camera_node
        pose = getattr(node, "exact_pose", None)
        if pose is None:
            return fallback(scene)
        return exact.rigid_inverse(pose), node.camera.get_projection_matrix(width=renderer.viewport_width,
                                                                            height=renderer.viewport_height)
    return matrices


COLOUR_ONLY = 1 << 20  # a render flag pyrender does not use: read back the colour buffer alone


def _colour_reader(renderer):
    """pyrender's framebuffer read-back, which resolves and converts the depth buffer on every frame,
    made to skip depth when the frame is rendered with COLOUR_ONLY (the same colour bytes; ~10% of a
    320×240 frame on llvmpipe, benchmarks/render.py)."""
    from OpenGL import GL

    full = renderer._read_main_framebuffer

    def read(scene, flags):
        if not flags & COLOUR_ONLY:
            return full(scene, flags)
        width, height = renderer._main_fb_dims
        GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, renderer._main_fb_ms)
        GL.glBindFramebuffer(GL.GL_DRAW_FRAMEBUFFER, renderer._main_fb)
        GL.glBlitFramebuffer(0, 0, width, height, 0, 0, width, height, GL.GL_COLOR_BUFFER_BIT, GL.GL_LINEAR)
        GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, renderer._main_fb)
        buf = GL.glReadPixels(0, 0, width, height, GL.GL_RGB, GL.GL_UNSIGNED_BYTE)
        colour = np.flip(np.frombuffer(buf, dtype=np.uint8).reshape((height, width, 3)), axis=0)
        return colour, None

    return read


@lru_cache(maxsize=1)
def _atlas_program_cache_class():
    """pyrender's shader cache, with mesh.frag (lit) and flat.frag (baked light) patched to sample
    the atlas (atlas.patch_mesh_frag) for primitives with a base-colour texture and a second UV set
    (the cell origin); every other program is pyrender's, text for text."""
    from pyrender.shader_program import ShaderProgramCache

    class AtlasProgramCache(ShaderProgramCache):
        def get_program(self, vertex_shader, fragment_shader, geometry_shader=None, defines=None):  # noqa: D102
            program = super().get_program(vertex_shader, fragment_shader, geometry_shader, defines)
            wanted = fragment_shader in ("mesh.frag", "flat.frag") and \
                {"TEXCOORD_1_LOC", "HAS_BASE_COLOR_TEX"} <= set(defines or {})
            if wanted and not program._in_context() and not getattr(program, "atlas_patched", False):
                load = program._load
                program._load = lambda fn: patch_mesh_frag(load(fn)) if fn.endswith(fragment_shader) else load(fn)
                program.atlas_patched = True
            return program

    return AtlasProgramCache


def _ordered_scene_class():
    """pyrender keeps lights in sets, so the order in which the shader sums them (and so the last
    bit of a pixel) would change from process to process; this scene hands them over by name."""
    import pyrender

    class OrderedLightScene(pyrender.Scene):
        @property
        def light_nodes(self):  # noqa: D102
            return sorted(super().light_nodes, key=lambda n: n.name or "")

    return OrderedLightScene


@lru_cache(maxsize=1)
def _atlas_texture_class():
    """A pyrender Texture whose mipmaps stop at level log2(SIZE): deeper levels would average
    neighbouring atlas cells, where a lone texture's chain simply ends (its 1×1 level)."""
    import pyrender
    from OpenGL import GL

    class AtlasTexture(pyrender.Texture):
        @property
        def source(self):  # noqa: D102
            return self._source

        @source.setter
        def source(self, value):  # an RGB uint8 page, shared with its AtlasPage (pyrender would copy it)
            self._source = value
            self._is_transparent = False

        def _add_to_context(self):  # noqa: D102
            super()._add_to_context()
            GL.glBindTexture(self.tex_type, self._texid)
            GL.glTexParameteri(self.tex_type, GL.GL_TEXTURE_MAX_LEVEL, MAX_LEVEL)
            GL.glBindTexture(self.tex_type, 0)

    return AtlasTexture


def surface_material(texture):
    """The one material every surface has, with its base-colour texture."""
    import pyrender

    return pyrender.MetallicRoughnessMaterial(baseColorTexture=texture, metallicFactor=0.0, roughnessFactor=ROUGHNESS)


def _remember(cache: OrderedDict, key: tuple, make):
    """cache[key], made if missing; the least recently used of more than _KEPT entries is dropped."""
    if key not in cache:
        cache[key] = make()
    cache.move_to_end(key)
    while len(cache) > _KEPT:
        cache.popitem(last=False)
    return cache[key]


def _atlas_pages(world: World, size: tuple[int, int]) -> list[tuple[AtlasPage, object]]:
    """The world's atlas pages (all its materials, sorted) and their pyrender textures in the context
    of this image size, kept for the next scene of the same materials: another traversal or condition
    of the world packs nothing, and in the same context uploads nothing."""
    key = tuple(sorted(world.materials.items()))
    pages = _remember(_PAGES, key, lambda: pack_atlas(material_images(world)))
    cls = _atlas_texture_class()
    textures = _remember(_TEXTURES, (size, key), lambda: [cls(source=p.image, source_channels="RGB") for p in pages])
    return list(zip(pages, textures))


def atlas_primitives(world: World, surf: Surfaces, size: tuple[int, int]) -> list:
    """One primitive per atlas page: UVs as before, the cell origin as TEXCOORD_1, baked colours
    (if any) as COLOR_0."""
    import pyrender

    pages = _atlas_pages(world, size)
    return [pyrender.Primitive(positions=b.positions, normals=b.normals, texcoord_0=b.uvs, texcoord_1=origins,
                               color_0=cols, indices=b.faces, material=surface_material(pages[i][1]))
            for i, b, origins, cols in page_batches(surf.batches, [p for p, _ in pages], surf.colours)]


def per_material_primitives(world: World, surf: Surfaces) -> list:
    """The reference path (the renderer before the atlas): one primitive and one repeating
    texture per material."""
    import pyrender

    images = material_images(world)
    out = []
    for name, batch in surf.batches.items():
        tex = pyrender.Texture(source=images[name], source_channels="RGB")
        out.append(pyrender.Primitive(positions=batch.positions, normals=batch.normals, texcoord_0=batch.uvs,
                                      color_0=None if surf.colours is None else surf.colours[name],
                                      indices=batch.faces, material=surface_material(tex)))
    return out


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
    """Builds the pyrender scene of a world under a condition once; renders any number of poses.

    `batching`: "atlas" (default: one draw call per atlas page) or "per-material" (the previous
    renderer, one draw call per material; the reference the atlas is compared with)."""

    name = "pyrender"

    def __init__(self, world: World, condition: Condition, camera: CameraModel, batching: Batching = "atlas",
                 route_xy: np.ndarray | None = None) -> None:
        import pyrender

        from topobench_sim.render.lens import View, views

        self.world, self.condition, self.camera, self.batching = world, condition, camera, batching
        light = condition.resolved_lighting()
        surf = surfaces(world, condition, route_xy)
        self.baked = surf.baked
        ambient = np.zeros(3) if self.baked else np.array(light.ambient)
        self.scene = _ordered_scene_class()(ambient_light=ambient, bg_color=np.zeros(4))
        k = camera.intrinsics
        if camera.lens.kind == "pinhole":  # the camera's own intrinsics, as given
            fov = math.degrees(2 * math.atan(k.width / 2 / k.fx))
            self.views = (View("front", 0.0, 0.0, fov, k.width, k.height),)
        else:
            self.views = views(camera.lens, k.width, k.height)  # the pinhole images a frame is composed from
        self.view_size = (self.views[0].width, self.views[0].height)
        if batching not in ("atlas", "per-material"):
            raise ValueError(f"unknown batching {batching!r}")
        self.chunks = []  # (bounding box, mesh node): culled against the view every frame
        for i, (box, part) in enumerate(surf.chunks() if self.baked else [(None, surf)]):
            prims = atlas_primitives(world, part, self.view_size) if batching == "atlas" \
                else per_material_primitives(world, part)
            node = self.scene.add(pyrender.Mesh(prims))
            node.order = i
            if box is not None:
                node.centre = box.mean(axis=0)
                self.chunks.append((box, node))
        self.lamps = []
        if not self.baked:
            self._add_lights(light)
        own = [(k.fx, k.fy, k.cx, k.cy)] if camera.lens.kind == "pinhole" else \
            [(v.focal_px, v.focal_px, v.width / 2, v.height / 2) for v in self.views]
        self.view_nodes = [self.scene.add(pyrender.IntrinsicsCamera(*c, znear=0.05, zfar=80.0)) for c in own]
        self.cam_node = self.view_nodes[0]
        self._lights = np.array(world.lights)
        self.flags = pyrender.RenderFlags.FLAT if self.baked else pyrender.RenderFlags.NONE

    def _add_lights(self, light) -> None:
        """A sun and the nearest ceiling lamps as pyrender lights (the procedural style: no baking)."""
        import pyrender

        if light.sun_intensity > 0:
            az, el = math.radians(light.sun_azimuth_deg), math.radians(light.sun_elevation_deg)
            direction = -np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)])
            z = -direction  # a directional light shines along its node's −z
            x = np.cross([0.0, 0.0, 1.0], z) if abs(z[2]) < 0.999 else np.array([1.0, 0.0, 0.0])
            x /= exact.norm(x)
            pose = np.eye(4)
            pose[:3, 0], pose[:3, 1], pose[:3, 2] = x, np.cross(z, x), z
            self.scene.add(pyrender.DirectionalLight(color=np.array(light.sun_colour), intensity=light.sun_intensity),
                           name="sun", pose=pose)
        if light.lamp_intensity > 0:
            for i in range(min(MAX_LAMPS, len(self.world.lights))):
                node = self.scene.add(pyrender.PointLight(color=np.array(light.lamp_colour),
                                                          intensity=light.lamp_intensity), name=f"lamp-{i}", pose=np.eye(4))
                self.lamps.append(node)

    def _cull(self, x: float, y: float, z: float, yaw: float, view, pitch: float = 0.0) -> None:
        """Show only the chunks whose bounding box may meet a view: for a level view, its horizontal
        field of view widened by a margin (nothing behind it); for a view up or down (a fisheye's
        cube faces), what lies within reach of its 90° cone between floor and ceiling. A pitched
        camera's views are culled by their frustum's own corner rays (`_cull_pitched`)."""
        if not self.chunks:
            return
        if pitch:
            visible = self._cull_pitched(x, y, z, yaw, view, pitch)
        elif abs(view.pitch_offset_rad) > 1e-6:
            visible = self._within_reach(x, y, max(WALL_REACH - z, z) * math.sqrt(2) + 0.5)
        else:
            visible = self._in_wedge(x, y, yaw + view.yaw_offset_rad, math.radians(view.fov_deg) / 2)
        for (_, node), v in zip(self.chunks, visible):
            node.mesh.is_visible = bool(v)

    def _within_reach(self, x: float, y: float, reach: float) -> np.ndarray:
        """Chunks whose bounding box comes within `reach` metres (horizontally) of the camera."""
        lo = np.array([b[0][:2] for b, _ in self.chunks]) - (x, y)
        hi = np.array([b[1][:2] for b, _ in self.chunks]) - (x, y)
        gap = np.hypot(*np.maximum(np.maximum(lo, -hi), 0.0).T)  # distance from the camera to each box
        return gap <= reach

    def _in_wedge(self, x: float, y: float, heading: float, half: float) -> np.ndarray:
        """Chunks whose bounding box meets the horizontal wedge from the camera `half` either side of
        `heading` (rad), widened by 8° and 0.1 m (nothing behind the camera: half + 8° < 90°)."""
        half = half + math.radians(8)
        flat = np.array([[[b[i][0], b[j][1]] for i in (0, 1) for j in (0, 1)] for b, _ in self.chunks]) - (x, y)
        fwd = np.array([math.cos(heading), math.sin(heading)])
        left = np.array([-math.sin(heading + half), math.cos(heading + half)])
        right = np.array([math.sin(heading - half), -math.cos(heading - half)])
        return ((exact.matmul(flat, fwd).max(axis=1) > -0.1) & (exact.matmul(flat, -left).max(axis=1) > -0.1)
                & (exact.matmul(flat, -right).max(axis=1) > -0.1))

    def _cull_pitched(self, x: float, y: float, z: float, yaw: float, view, pitch: float) -> np.ndarray:
        """The chunks a view of a pitched camera may see. Its frustum is the cone of its four corner
        rays. If they all point down (or all up), it meets the floor (ceiling) no farther away than a
        corner ray does, and only chunks within that reach are shown. Otherwise all it sees lies, on
        the floor plan, inside the cone of the corner rays' headings: the arc they span (the circle
        less its largest gap between two of them), and chunks outside it are left out — all are shown
        where that arc spans 160° or more."""
        from topobench_sim.render.lens import view_pose

        pose = view_pose(view, x, y, z, yaw, pitch)
        forward, left, up = -pose[:3, 2], -pose[:3, 0], pose[:3, 1]
        tx = math.tan(math.radians(view.fov_deg) / 2)
        ty = tx * view.height / view.width
        rays = np.array([forward + a * tx * left + b * ty * up for a in (-1, 1) for b in (-1, 1)])
        flat = np.hypot(rays[:, 0], rays[:, 1])
        if np.all(rays[:, 2] < -1e-6) or np.all(rays[:, 2] > 1e-6):
            rise = max(WALL_REACH - z, z)
            return self._within_reach(x, y, rise * float(np.max(flat / np.abs(rays[:, 2]))) + 0.5)
        angles = np.sort(np.arctan2(rays[flat > 1e-9, 1], rays[flat > 1e-9, 0]))
        gaps = np.diff(np.r_[angles, angles[:1] + 2 * math.pi])
        k = int(np.argmax(gaps))
        span = 2 * math.pi - float(gaps[k])
        if span >= math.radians(160):
            return np.ones(len(self.chunks), bool)
        start = float(angles[(k + 1) % len(angles)])  # the arc runs from the end of the largest gap
        return self._in_wedge(x, y, start + span / 2, span / 2)

    def _place_lamps(self, x: float, y: float) -> None:
        if not self.lamps:
            return
        d = np.hypot(self._lights[:, 0] - x, self._lights[:, 1] - y)
        for node, idx in zip(self.lamps, np.argsort(d, kind="stable")):
            pose = np.eye(4)
            pose[:3, 3] = self._lights[idx]
            self.scene.set_pose(node, pose)

    def render(self, poses: np.ndarray, depth: bool = False):
        """RGB uint8 images through the camera's lens (and, for a pinhole lens, float32 depth in
        metres when `depth`) for (n, 4) poses x, y, z, yaw, or (n, 5) with the camera's pitch (rad,
        positive up) as the fifth column; the sensor's effects come after
        (render/camera.py, applied along a traversal)."""
        return self.render_in(_offscreen(*self.view_size, atlas_shader=True), poses, depth)

    def render_in(self, ctx, poses: np.ndarray, depth: bool = False):
        """`render` in a given offscreen context (tests compare shader sets); the scene's buffers
        then belong to that context."""
        from topobench_sim.render.lens import compose, view_pose

        if depth and self.camera.lens.kind != "pinhole":
            raise ValueError("depth is rendered for a pinhole lens only")
        colours, depths = [], []
        flags = self.flags if depth else self.flags | COLOUR_ONLY  # COLOUR_ONLY: ignored where not hooked
        k = self.camera.intrinsics
        for pose in np.asarray(poses, dtype=float):
            x, y, z, yaw = pose[:4]
            pitch = float(pose[4]) if len(pose) > 4 else 0.0
            self._place_lamps(x, y)
            images = []
            for view, node in zip(self.views, self.view_nodes):
                if pitch:
                    self._cull(x, y, z, yaw, view, pitch)
                else:
                    self._cull(x, y, z, yaw, view)
                self.scene.main_camera_node = node
                node.exact_pose = view_pose(view, x, y, z, yaw, pitch)  # the view matrix comes from it (_exact_view)
                self.scene.set_pose(node, node.exact_pose)
                colour, dep = ctx.render(self.scene, flags)
                images.append(np.ascontiguousarray(colour[:, :, :3]))
            colours.append(images[0] if self.camera.lens.kind == "pinhole" else
                           compose(self.camera.lens, images, k.width, k.height))
            if depth:
                depths.append(dep.astype(np.float32))
        return (colours, depths) if depth else colours
