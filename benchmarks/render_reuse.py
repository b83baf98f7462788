"""How many frames of a world variant's mapping tour a frame-level incremental render could reuse:
the share of keyframes whose view sees no chunk that differs from the variant already rendered.

Issue 28 asked for a render that re-draws only the frames whose view can see a changed region, for
the world variants a generation round builds from one already rendered. This measures its ceiling
before building it. For each single-storey shipped scene, world 1 of round 0 ("as-is") and the same
seed with its twins half as faithful ("lower": what a later round changed) are built; the renderer's
chunks (6 m columns) of both are compared, and each keyframe of the mapping tour counts as reusable
when none of the chunks its views are culled to (the renderer's own wedge test) differs. Two
figures: chunks compared by geometry alone (positions, UVs, faces: the most a cull-level reuse could
hope for) and by everything the renderer draws (with the baked vertex light as well, which carries
light between rooms). Reuse would also need each frame's exposure state (the sensor's auto-exposure
lags over frames), which this ceiling leaves out.

Run: .venv/bin/python benchmarks/render_reuse.py [--recipe generators/topobench-sim.yaml]
"""

from __future__ import annotations

import argparse
import hashlib
from pathlib import Path

import numpy as np

from topobench_sim.generate.pipeline import _world_tours
from topobench_sim.generate.recipe import load_generator
from topobench_sim.generate.units import RenderUnit, environment, unit_route, variant_recipe
from topobench_sim.render.base import camera_model, camera_poses
from topobench_sim.render.pyrender_backend import PyrenderRenderer
from topobench_sim.render.surfaces import surfaces
from topobench_sim.world import build_world, load_recipe

ROOT = Path(__file__).resolve().parents[1]


def chunk_digests(chunks, with_light: bool) -> list[str]:
    """One digest per chunk of what it draws: its box and triangles, and its baked light if asked."""
    out = []
    for box, part in chunks:
        h = hashlib.sha256(box.tobytes())
        for name in sorted(part.batches):
            b = part.batches[name]
            for a in (b.positions, b.uvs, b.faces):
                h.update(np.ascontiguousarray(a).tobytes())
            h.update(name.encode())
            if with_light and part.colours is not None:
                h.update(part.colours[name].tobytes())
        out.append(h.hexdigest())
    return out


def reusable(renderer: PyrenderRenderer, poses: np.ndarray, changed: np.ndarray) -> int:
    """Keyframes none of whose views is culled to a changed chunk."""
    n = 0
    for x, y, _, yaw in poses[:, :4]:
        seen = np.zeros(len(renderer.chunks), bool)
        for view in renderer.views:
            seen |= renderer._in_wedge(x, y, yaw + view.yaw_offset_rad, np.radians(view.fov_deg) / 2)
        n += not (seen & changed).any()
    return n


def main() -> None:
    """Print, per scene, the chunks that differ and the share of mapping keyframes a reuse could keep."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--recipe", type=Path, default=ROOT / "generators" / "topobench-sim.yaml")
    args = ap.parse_args()
    rec = load_generator(args.recipe)
    cond = rec.map_condition.condition(rec.seed)
    print("| scene | chunks | differ by geometry | by all drawn | mapping keyframes | reusable, geometry | reusable, all |")
    print("|---|---|---|---|---|---|---|")
    for path in rec.scenes:
        scene = load_recipe(path)
        if scene.storeys > 1:
            continue  # a building's storeys are lowered as a whole: every frame of an upper storey changes
        _, first = environment(scene, 0, 1, "as-is")
        w0, w1 = build_world(first), build_world(variant_recipe(scene, first.seed, "lower"))
        regions, wing, _, tour_of = _world_tours(first)
        mapped = [r for r in regions if r not in wing]
        unit = RenderUnit(str(path), first.seed, "as-is", tour_of(mapped, mapped[0]), rec.map_condition, rec.seed,
                          rec.seed, rec.spacing, "")
        route = unit_route(w0, unit)
        cam = camera_model(w0.recipe.camera)
        renderer = PyrenderRenderer(w0, cond, cam, route_xy=route.xy)
        c0, c1 = surfaces(w0, cond, route.xy).chunks(), surfaces(w1, cond, route.xy).chunks()
        poses = camera_poses(route, cam.height_m)
        row = [scene.name, str(len(c0))]
        shares = []
        for light in (False, True):
            d0, d1 = chunk_digests(c0, light), chunk_digests(c1, light)
            # a chunk's digest holds its box: one whose contents moved its bounds differs
            changed = np.array([a != b for a, b in zip(d0, d1)]) if len(d0) == len(d1) else np.ones(len(c0), bool)
            row.append(str(int(changed.sum())))
            k = reusable(renderer, poses, changed)
            shares.append(f"{k} ({k / len(poses):.0%})")
        print("| " + " | ".join(row + [str(len(poses))] + shares) + " |")


if __name__ == "__main__":
    main()
