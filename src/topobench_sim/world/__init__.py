"""Synthetic worlds (DESIGN §1): recipes → floor plan, materials, furniture, twins, lighting, geodesics."""

from topobench_sim.world.build import World, build_world
from topobench_sim.world.conditions import LIGHTING_PRESETS, Condition
from topobench_sim.world.geodesic import GeodesicOracle
from topobench_sim.world.recipe import CameraSpec, SceneRecipe, TwinSpec, load_recipe


def world_summary(world: World) -> dict:
    """What a world holds, as JSON: regions, twins, lights, counts; for a catalog world the asset
    libraries (name, sha256) and every asset it uses with its creator and licence; for a storey of a
    building, how many storeys there are, their height, the core and each storey's fidelity."""
    from topobench_sim.world.attribution import credits_json, world_credits

    return {"name": world.recipe.name, "layout": world.recipe.layout, "seed": world.recipe.seed,
            "style": world.recipe.style,
            "libraries": [{"name": n, "sha256": d} for n, d in world.libraries],
            "assets": credits_json(world_credits(world)),
            "size": list(world.plan.size),
            "regions": [{"id": r.id, "kind": r.kind, "rect": [r.x0, r.y0, r.x1, r.y1], "group": r.group,
                         "door_side": r.door_side} for r in world.plan.regions],
            "twins": [{"source": t.source, "target": t.target, "fidelity": t.fidelity} for t in world.recipe.twins],
            "objects": len(world.elements), "materials": len(world.materials),
            "walkable_m2": round(float(world.free.sum()) * 0.01, 2),
            **({"storeys": world.recipe.storeys, "storey_height_m": world.recipe.storey_height_m,
                "core": world.recipe.core, "storey_fidelity": list(world.recipe.storey_fidelity)}
               if world.recipe.storeys > 1 else {})}


__all__ = ["CameraSpec", "Condition", "GeodesicOracle", "LIGHTING_PRESETS", "SceneRecipe", "TwinSpec", "World",
           "build_world", "load_recipe", "world_summary"]
