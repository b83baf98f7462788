"""Frames per second of each shipped scene at 320×240 and 640×480 (pyrender, EGL; through each scene's
lens, before the sensor's effects): the atlas renderer (one draw call per atlas page and chunk, chunks
culled against each view) against the per-material one and against a probe of the same geometry drawn
whole as one mesh with one texture (what this machine draws without culling), all in one run.

Run: .venv/bin/python benchmarks/render.py [--frames 24] [--rounds 3]

The three renderers of a scene take turns, `--rounds` times, each timing `--frames` frames after
one untimed frame (the context uploads the scene it switches to); a renderer's figure is its best
round, so that other jobs on the machine weigh less on the ratios.
"""

from __future__ import annotations

import argparse
import time
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from topobench_sim.render import camera_model
from topobench_sim.render.pyrender_backend import PyrenderRenderer, surface_material
from topobench_sim.render.surfaces import surfaces
from topobench_sim.routes import RouteSpec, plan_route
from topobench_sim.world import Condition, GeodesicOracle, build_world, load_recipe
from topobench_sim.world.materials import material_images
from topobench_sim.world.meshes import concat
from topobench_sim.world.record import World

SCENES = Path(__file__).resolve().parents[1] / "scenes"
SIZES = ((320, 240), (640, 480))


@dataclass
class SceneResult:
    """Per image size: fps of each renderer kind; draw calls of each; scene set-up seconds."""

    name: str
    fps: dict[tuple[int, int], dict[str, float]]
    calls: dict[str, int]
    setup_s: dict[str, float]


def probe(world: World, condition: Condition, cam) -> PyrenderRenderer:
    """The same scene, lights (or baked light) and camera, its geometry one primitive with one
    (repeating) texture, drawn whole (no culling)."""
    import pyrender

    r = PyrenderRenderer(world, condition, cam)
    for node in list(r.scene.mesh_nodes):
        r.scene.remove_node(node)
    r.chunks = []
    surf = surfaces(world, condition)
    batch = concat(list(surf.batches.values()))
    colours = None if surf.colours is None else np.concatenate([surf.colours[n] for n in surf.batches])
    images = material_images(world)
    tex = pyrender.Texture(source=images[min(images)], source_channels="RGB")
    r.scene.add(pyrender.Mesh([pyrender.Primitive(positions=batch.positions, normals=batch.normals, texcoord_0=batch.uvs,
                                                  color_0=colours, indices=batch.faces, material=surface_material(tex))]))
    return r


def renderers(world: World, condition: Condition, cam) -> tuple[dict[str, PyrenderRenderer], dict[str, float]]:
    """The three renderers of a scene and the seconds each took to set up."""
    makers = {"old": lambda: PyrenderRenderer(world, condition, cam, batching="per-material"),
              "new": lambda: PyrenderRenderer(world, condition, cam), "probe": lambda: probe(world, condition, cam)}
    out, setup = {}, {}
    for kind, make in makers.items():
        t0 = time.perf_counter()
        out[kind] = make()
        setup[kind] = time.perf_counter() - t0
    return out, setup


def fps(renderer: PyrenderRenderer, poses: np.ndarray) -> float:
    """Frames per second over `poses`, after one untimed frame."""
    renderer.render(poses[:1])
    t0 = time.perf_counter()
    renderer.render(poses)
    return len(poses) / (time.perf_counter() - t0)


def measure(path: Path, frames: int, rounds: int, sizes=SIZES) -> SceneResult:
    """Best-of-rounds fps of the old, new and probe renderers of one scene, per image size."""
    recipe = load_recipe(path)
    world = build_world(recipe)
    regions = [r.id for r in world.plan.regions]
    route = plan_route(world, GeodesicOracle(world.free), RouteSpec((regions[0], regions[-1]), spacing=0.4))
    poses = np.column_stack([route.xy, np.full(len(route.xy), recipe.camera.height_m), route.yaw])[:frames]
    condition = Condition("day")
    result = SceneResult(recipe.name, {}, {}, {})
    for w, h in sizes:
        cam = camera_model(replace(recipe.camera, width=w, height=h))
        rs, setup = renderers(world, condition, cam)
        result.setup_s = result.setup_s or setup  # the first size's: the atlas is packed once per world
        result.calls = {k: sum(len(m.primitives) for m in r.scene.meshes) for k, r in rs.items()}
        runs: dict[str, list[float]] = {k: [] for k in rs}
        for _ in range(rounds):
            for k, r in rs.items():
                runs[k].append(fps(r, poses))
        result.fps[(w, h)] = {k: max(v) for k, v in runs.items()}
    return result


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=24)
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args()
    import pyrender  # noqa: F401  (imported before any set-up is timed)

    results = [measure(p, args.frames, args.rounds) for p in sorted(SCENES.glob("*.yaml"))]
    head = f"{'scene':<17}{'calls old→new':>14}{'set-up s old/new':>18}"
    for w, h in SIZES:
        head += f" | {f'{w}×{h}: old':>13}{'new':>7}{'probe':>7}{'new/probe':>10}{'new/old':>8}"
    print(head)
    for r in results:
        calls = f"{r.calls['old']}→{r.calls['new']}"
        setup = f"{r.setup_s['old']:.2f}/{r.setup_s['new']:.2f}"
        line = f"{r.name:<17}{calls:>14}{setup:>18}"
        for size in SIZES:
            f = r.fps[size]
            line += (f" | {f['old']:>13.1f}{f['new']:>7.1f}{f['probe']:>7.1f}{f['new'] / f['probe']:>10.2f}"
                     f"{f['new'] / f['old']:>8.2f}")
        print(line)
    print(f"fps: best of {args.rounds} rounds of {args.frames} frames, renderers taking turns; probe: the same "
          "geometry as one mesh with one texture")


if __name__ == "__main__":
    main()
