"""Export a world as glTF binary (`.glb`, y-up as glTF wants) for other renderers, habitat-sim included."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from topobench_sim.extras import require
from topobench_sim.io.atomic import write_bytes_atomic
from topobench_sim.world.conditions import Condition
from topobench_sim.world.record import World

Z_UP_TO_Y_UP = np.array([[1, 0, 0, 0], [0, 0, 1, 0], [0, -1, 0, 0], [0, 0, 0, 1]], float)


def export_glb(world: World, path: Path, condition: Condition | None = None) -> Path:
    """Write the world (as `condition` shows it, by default the plain day) with one textured mesh per
    material (its geometry as the renderer draws it; lighting is the importer's)."""
    require("sim", "exporting a world")
    import trimesh
    from PIL import Image

    from topobench_sim.render.surfaces import geometry
    from topobench_sim.world.materials import material_images

    images = material_images(world)
    scene = trimesh.Scene()
    for name, batch in geometry(world, condition).items():
        if name in world.outdoor:
            continue  # the sky and ground around the building are the importer's to draw
        material = trimesh.visual.material.PBRMaterial(
            baseColorTexture=Image.fromarray(images[name]), metallicFactor=0.0, roughnessFactor=0.85, name=name)
        visual = trimesh.visual.TextureVisuals(uv=batch.uvs, material=material)
        mesh = trimesh.Trimesh(vertices=batch.positions, faces=batch.faces, vertex_normals=batch.normals,
                               visual=visual, process=False)
        mesh.apply_transform(Z_UP_TO_Y_UP)
        scene.add_geometry(mesh, node_name=name, geom_name=name)
    write_bytes_atomic(Path(path), scene.export(file_type="glb"))
    return Path(path)
