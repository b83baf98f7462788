"""Top-down map of a world: walkable space, walls, furniture, regions, twins and routes."""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np

from topobench_sim.report.plots import _pyplot, legend_below, unique_entries
from topobench_sim.world.layouts import RES

ROUTE_COLOURS = ("C2", "C4", "C1", "C6", "C8", "C9", "C5", "C7")  # never the red of twin links or the blue of their sources


def world_map(world, path: Path, routes: Sequence[tuple] = (), title: str | None = None,
              window: tuple[float, float, float, float] | None = None) -> None:
    """Write a PNG of the floor plan with region names, twin links (with fidelity) and routes: each
    (label, xy), or (label, xy, yaw) to mark every keyframe and the way its camera looks, named in a
    legend below the map so that it covers no room. `window` (x0, y0, x1, y1, metres) draws only that part, larger."""
    plt = _pyplot()
    from matplotlib.patches import Polygon, Rectangle

    sx, sy = world.plan.size
    x0, y0, x1, y1 = window or (0.0, 0.0, sx, sy)
    scale = 2.2 if window is None else 1.2
    clip = {} if window is None else {"clip_on": True}  # labels and links outside the window stay out
    fig, ax = plt.subplots(figsize=(max(6.0, (x1 - x0) / scale), max(4.0, (y1 - y0) / scale)), layout="constrained")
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
        ax.text(*r.center, r.id, ha="center", va="center", fontsize=6, color="0.25", **clip)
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
            link = ax.annotate("", xy=b, xytext=a, **clip, arrowprops=dict(arrowstyle="->", color="tab:red", lw=1.2,
                                                                   connectionstyle="arc3,rad=0.25"))
            if window is not None:
                link.arrow_patch.set_clip_box(ax.bbox)
            ax.text(b[0], b[1] - 0.6, f"twin of {source}, f={t.fidelity:g}", color="tab:red", fontsize=6,
                    ha="center", **clip)
    _draw_routes(ax, routes, 0.35 if window is None else 0.6)
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    wing = ", hatched: unmapped wing" if unmapped else ""
    ax.set_title(title or f"{world.recipe.name} ({world.recipe.layout}, seed {world.recipe.seed}{wing})", fontsize=9)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    legend_below(fig, *unique_entries([ax]))
    fig.savefig(path, metadata={"Software": None})
    plt.close(fig)


def _draw_routes(ax, routes: Sequence[tuple], tick: float) -> None:
    """Each route's line and start; with yaw, its keyframes and where each camera looks (`tick` m)."""
    for i, (label, xy, *yaw) in enumerate(routes):
        xy, colour = np.asarray(xy), ROUTE_COLOURS[i % len(ROUTE_COLOURS)]
        ax.plot(xy[:, 0], xy[:, 1], "-", lw=1.4, color=colour, label=label)
        ax.plot(xy[:1, 0], xy[:1, 1], "o", color=colour, ms=4)
        if yaw:
            look = np.stack([np.cos(yaw[0]), np.sin(yaw[0])], axis=1) * tick
            ax.plot(xy[:, 0], xy[:, 1], ".", color=colour, ms=3)
            ax.quiver(xy[:, 0], xy[:, 1], look[:, 0], look[:, 1], color=colour, angles="xy", scale_units="xy",
                      scale=1.0, width=0.0022, headwidth=3, headlength=3, alpha=0.8)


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


def preview_map(recipe_path: Path, spec, out: Path, force: bool = False, motion=None) -> Path:
    """`topobench world preview`: the recipe's world map, with the route `spec` plans when given —
    and, given a `motion` (routes/motion.py TestMotion), the same route driven as a test robot would,
    its keyframes and camera headings beside the planned line's. A building of several storeys is drawn
    on its ground storey's plan (every storey is built to it), the routes of every storey on it."""
    from topobench_sim.io.atomic import refuse_overwrite
    from topobench_sim.world import load_recipe

    refuse_overwrite(out, force)
    world, route_of = _route_planner(load_recipe(recipe_path), spec)
    routes = []
    if spec is not None:
        planned = route_of(None)
        if motion is None:
            routes.append((",".join(spec.waypoints), planned.xy))
        else:
            driven = route_of(motion)
            routes.append((f"planned (a mapping tour): every {spec.spacing:g} m", planned.xy, planned.yaw))
            routes.append((f"driven (a test tour): {len(driven.xy)} keyframes in {driven.t[-1]:.0f} s",
                           driven.xy, driven.yaw))
    world_map(world, out, routes)
    return Path(out)


def _route_planner(recipe, spec):
    """The world a preview draws (a building's ground storey) and route(motion): the spec's route through
    it, planned (motion None) or driven."""
    if recipe.storeys > 1:
        from topobench_sim.routes.storeys import plan_storey_route
        from topobench_sim.world.storeys import build_building

        building = build_building(recipe)
        return building.storeys[0], lambda motion: plan_storey_route(building, spec, motion).route
    from topobench_sim.routes import plan_route
    from topobench_sim.routes.motion import drive_route
    from topobench_sim.world import GeodesicOracle, build_world

    world = build_world(recipe)
    oracle = GeodesicOracle(world.free)

    def route(motion):
        return plan_route(world, oracle, spec) if motion is None else drive_route(world, oracle, spec, motion)

    return world, route
