"""Top-down map of a world: walkable space, walls, furniture, regions, twins and routes."""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np

from topobench_sim.report.plots import _pyplot
from topobench_sim.world.layouts import RES


def world_map(world, path: Path, routes: Sequence[tuple[str, np.ndarray]] = ()) -> None:
    """Write a PNG of the floor plan with region names, twin links (with fidelity) and routes."""
    plt = _pyplot()
    from matplotlib.patches import Polygon, Rectangle

    sx, sy = world.plan.size
    fig, ax = plt.subplots(figsize=(max(6.0, sx / 2.2), max(4.0, sy / 2.2)))
    ax.imshow(np.where(world.free, 1.0, 0.82), cmap="gray", vmin=0, vmax=1, origin="lower",
              extent=(0, world.free.shape[1] * RES, 0, world.free.shape[0] * RES), interpolation="nearest")
    twins = {dst for t in world.recipe.twins for _, dst in t.pairs}
    sources = {src for t in world.recipe.twins for src, _ in t.pairs}
    unmapped = set(world.unmapped_regions())
    for r in world.plan.regions:
        colour = "tab:red" if r.id in twins else "tab:blue" if r.id in sources else "none"
        ax.add_patch(Rectangle((r.x0, r.y0), r.width, r.depth, fill=colour != "none", alpha=0.12,
                               facecolor=colour if colour != "none" else None, edgecolor="0.55", lw=0.6))
        if r.id in unmapped:  # the wing that mapping traversals never enter
            ax.add_patch(Rectangle((r.x0, r.y0), r.width, r.depth, fill=False, hatch="//", edgecolor="0.6", lw=0))
        ax.text(*r.center, r.id, ha="center", va="center", fontsize=6, color="0.25")
    for b in world.structure:
        if b.center[2] > 0.5 and b.center[2] < 2.0:
            ax.add_patch(Polygon(b.footprint(), closed=True, color="0.1", lw=0))
    for e in world.elements:
        for b in e.boxes:
            if b.center[2] - b.size[2] / 2 < 1.0:
                ax.add_patch(Polygon(b.footprint(), closed=True, color="tab:brown", alpha=0.5, lw=0))
        for p in e.pieces:
            if p.z < 1.0 and e.kind not in ("door", "window"):
                ax.add_patch(Polygon(p.footprint(), closed=True, color="tab:brown", alpha=0.5, lw=0))
    for t in world.recipe.twins:
        for source, target in t.pairs:  # each region of a suite
            a, b = world.plan.region(source).center, world.plan.region(target).center
            ax.annotate("", xy=b, xytext=a, arrowprops=dict(arrowstyle="->", color="tab:red", lw=1.2,
                                                            connectionstyle="arc3,rad=0.25"))
            ax.text(b[0], b[1] - 0.6, f"twin of {source}, f={t.fidelity:g}", color="tab:red", fontsize=6, ha="center")
    for i, (label, xy) in enumerate(routes):
        xy = np.asarray(xy)
        ax.plot(xy[:, 0], xy[:, 1], "-", lw=1.4, color=f"C{(i + 2) % 10}", label=label)
        ax.plot(xy[:1, 0], xy[:1, 1], "o", color=f"C{(i + 2) % 10}", ms=4)
    if routes:
        ax.legend(fontsize=7, loc="upper right")
    ax.set_xlim(0, sx)
    ax.set_ylim(0, sy)
    ax.set_aspect("equal")
    wing = ", hatched: unmapped wing" if unmapped else ""
    ax.set_title(f"{world.recipe.name} ({world.recipe.layout}, seed {world.recipe.seed}{wing})", fontsize=9)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    fig.tight_layout()
    fig.savefig(path, metadata={"Software": None})
    plt.close(fig)


def write_world_folder(world, out: Path, force: bool = False) -> Path:
    """`topobench world build`'s folder: world.glb (for other renderers), world.json (the summary) and map.png."""
    from topobench_sim.io.atomic import dumps_json, staged_dir
    from topobench_sim.world import world_summary
    from topobench_sim.world.export import export_glb

    with staged_dir(out, force) as tmp:
        export_glb(world, tmp / "world.glb")
        (tmp / "world.json").write_text(dumps_json(world_summary(world)), encoding="utf-8")
        world_map(world, tmp / "map.png")
    return Path(out)


def preview_map(recipe_path: Path, spec, out: Path, force: bool = False) -> Path:
    """`topobench world preview`: the recipe's world map, with the route `spec` plans when given."""
    from topobench_sim.io.atomic import refuse_overwrite
    from topobench_sim.routes import plan_route
    from topobench_sim.world import GeodesicOracle, build_world, load_recipe

    refuse_overwrite(out, force)
    recipe = load_recipe(recipe_path)
    if recipe.storeys > 1:  # every storey is built to the ground storey's plan: its map, the route on it
        from topobench_sim.routes.storeys import plan_storey_route
        from topobench_sim.world.storeys import build_building

        building = build_building(recipe)
        routes = [] if spec is None else [(",".join(spec.waypoints), plan_storey_route(building, spec).route.xy)]
        world_map(building.storeys[0], out, routes)
        return Path(out)
    world = build_world(recipe)
    routes = []
    if spec is not None:
        routes.append((",".join(spec.waypoints), plan_route(world, GeodesicOracle(world.free), spec).xy))
    world_map(world, out, routes)
    return Path(out)
