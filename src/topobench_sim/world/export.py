"""Export a world as glTF binary (`.glb`, y-up as glTF wants) for other renderers, habitat-sim included."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from topobench_sim.extras import require
from topobench_sim.io.atomic import write_bytes_atomic
from topobench_sim.world.build import World, clutter_material
from topobench_sim.world.conditions import Condition, apply_condition
from topobench_sim.world.geometry import merge_by_material
from topobench_sim.world.textures import make_texture

Z_UP_TO_Y_UP = np.array([[1, 0, 0, 0], [0, 0, 1, 0], [0, -1, 0, 0], [0, 0, 0, 1]], float)


def export_glb(world: World, path: Path, condition: Condition | None = None) -> Path:
    """Write the world (as `condition` shows it) with one textured mesh per material."""
    require("sim", "exporting a world")
    import trimesh
    from PIL import Image

    elements = world.elements if condition is None else apply_condition(
        world.elements, condition, world.plan.regions, clutter_material())
    scene = trimesh.Scene()
    for name, batch in merge_by_material(world.boxes(elements)).items():
        material = trimesh.visual.material.PBRMaterial(
            baseColorTexture=Image.fromarray(make_texture(world.materials[name])), metallicFactor=0.0,
            roughnessFactor=0.85, name=name)
        mesh = trimesh.Trimesh(vertices=batch.positions, faces=batch.faces, vertex_normals=batch.normals,
                               visual=trimesh.visual.TextureVisuals(uv=batch.uvs, material=material), process=False)
        mesh.apply_transform(Z_UP_TO_Y_UP)
        scene.add_geometry(mesh, node_name=name, geom_name=name)
    write_bytes_atomic(Path(path), scene.export(file_type="glb"))
    return Path(path)
