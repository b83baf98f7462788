"""Catalog-furnished worlds, built from tiny Sweet Home 3D libraries written in the real layout
(tests/assets/sh3d_fixture.py) with the real reader, finish schedule, placement and renderer: one
door model and one chair and desk family throughout, models at their catalog sizes, never
overlapping, doors in doorways, windows in outer walls, lights at the ceiling, twins that copy
asset ids, materials and placements; the same recipe renders the same bytes."""

import math

import numpy as np
import pytest

from topobench_sim.assets import load_assets
from topobench_sim.world import Condition, GeodesicOracle, SceneRecipe, TwinSpec, build_world, world_summary
from topobench_sim.world.attribution import world_credits
from topobench_sim.world.layouts import WALL_HEIGHT
from tests.conftest import plain_camera


def _recipe(**kw) -> SceneRecipe:
    base = dict(name="cat", layout="corridor", size=(24.0, 12.0), seed=5, rooms=6, furniture_density=0.9,
                camera=plain_camera(64, 48), twins=(TwinSpec("room-0", "room-4", 1.0),))
    base.update(kw)
    return SceneRecipe(**base)


@pytest.fixture
def world(fixture_assets):
    return build_world(_recipe())


def _pieces(world, kind):
    return [p for e in world.elements if e.kind == kind for p in e.pieces]


def test_one_model_per_shared_role_throughout_the_building(world):
    desks = [e for e in world.elements if e.kind == "desk"]
    assert len(desks) >= 4
    assert len({e.pieces[0].model for e in desks}) == 1 and len({e.pieces[1].model for e in desks}) == 1  # desk, chair
    doors = [e for e in world.elements if e.kind == "door"]
    assert len(doors) == 6 and len({(e.pieces[0].model, e.pieces[1].model) for e in doors}) == 1
    assert len({p.model for p in _pieces(world, "light")}) == 1


def test_furniture_stands_at_its_catalog_size_inside_its_room_and_never_on_other_furniture(world):
    assets = load_assets()
    fixtures = ("door", "window", "light", "partitions")
    for e in world.elements:
        if e.kind in fixtures:
            continue
        r = world.plan.region(e.region)
        for p in e.pieces:
            m = assets.model(p.model)
            assert p.size == pytest.approx((m.width, m.depth, m.height)), e.id
            fp = p.footprint()
            assert fp[:, 0].min() >= r.x0 - 1e-6 and fp[:, 0].max() <= r.x1 + 1e-6, e.id
            assert fp[:, 1].min() >= r.y0 - 1e-6 and fp[:, 1].max() <= r.y1 + 1e-6, e.id
    low = [(e.id, p.footprint()) for e in world.elements if e.kind not in fixtures for p in e.pieces if p.z < 1.0]
    for i, (a, fa) in enumerate(low):
        for b, fb in low[i + 1:]:
            if a == b:
                continue  # a set (a desk and its tucked-in chair) is one element
            (ax0, ay0), (ax1, ay1) = fa.min(0), fa.max(0)
            (bx0, by0), (bx1, by1) = fb.min(0), fb.max(0)
            assert not (ax0 < bx1 - 1e-6 and bx0 < ax1 - 1e-6 and ay0 < by1 - 1e-6 and by0 < ay1 - 1e-6), (a, b)


def test_doors_in_doorways_windows_in_outer_walls_lights_at_the_ceiling(world):
    frames = [e.pieces[0] for e in world.elements if e.kind == "door"]
    for d in world.plan.doors:
        centre = ((d.x0 + d.x1) / 2, (d.y0 + d.y1) / 2)
        assert any(math.dist(centre, f.footprint().mean(axis=0)) < 0.2 for f in frames), centre
    sx, sy = world.plan.size
    for w in _pieces(world, "window"):
        cx, cy = w.footprint().mean(axis=0)
        assert min(cx, sx - cx, cy, sy - cy) < 0.4, (cx, cy)  # on the building's outline
    tops = [p.top for p in _pieces(world, "light")]
    assert tops and np.allclose(tops, WALL_HEIGHT, atol=0.01)
    assert len(world.lights) == len(tops)


def test_every_region_stays_reachable(world):
    centres = np.array([r.center for r in world.plan.regions])
    assert np.isfinite(GeodesicOracle(world.free).distances(centres[:1], centres)).all()


def _relative(world, region):
    r = world.plan.region(region)
    return sorted((e.kind, p.model, p.materials, round(p.x - r.x0, 6), round(p.y - r.y0, 6), round(p.yaw, 6))
                  for e in world.elements if e.region == region and e.kind not in ("door", "window", "light")
                  for p in e.pieces)


def test_an_exact_twin_copies_asset_ids_materials_and_placements(world):
    assert world.region_materials["room-4"] == world.region_materials["room-0"]
    assert _relative(world, "room-4") == _relative(world, "room-0") and _relative(world, "room-0")


def test_a_half_twin_swaps_half_of_its_items_for_others_of_the_same_role(fixture_assets):
    from topobench_sim.world.finish import ROLES

    world = build_world(_recipe(twins=(TwinSpec("room-0", "room-4", 0.5),)))
    fixtures = ("door", "window", "light")  # the building's, not the room's: twins do not copy them
    src = {e.id.split("/", 1)[1]: e for e in world.elements if e.region == "room-0" and e.kind not in fixtures}
    dst = {e.id.split("/", 1)[1]: e for e in world.elements if e.region == "room-4" and e.kind not in fixtures}
    same = sum(1 for k, e in dst.items() if k in src and [p.model for p in e.pieces] == [p.model for p in src[k].pieces])
    changed = len(src) - same
    surfaces = sum(world.region_materials["room-4"][s] != world.region_materials["room-0"][s] for s in ("floor", "wall"))
    assert set(dst) == set(src)  # nothing is dropped: a unit that cannot change leaves the turn to another
    assert changed + surfaces == round(0.5 * (len(src) + 2))
    for k, e in dst.items():
        for p, q in zip(e.pieces, src[k].pieces):
            if p.model != q.model:  # a swap stays in the role: another of the same candidates, inside the old box
                assert any(p.model in keys and q.model in keys for keys in ROLES.values()), (p.model, q.model)
                assert all(a <= b + 0.02 for a, b in zip(p.size, q.size)), (p.model, q.model)
                assert not any(abs(o.z - q.top) < 0.02 for o in src[k].pieces if o is not q)  # it carried nothing


def test_a_swap_never_grows_a_model_out_of_its_place(fixture_assets):
    from topobench_sim.world.catalog import _swapped
    from topobench_sim.world.finish import choose_finish
    from topobench_sim.world.furniture import Element
    from topobench_sim.world.pieces import Piece

    assets = load_assets()
    finish = choose_finish(assets, "neutral", True, 1)
    desk_key = finish.model("desk")
    m = assets.model(desk_key)
    rng = np.random.default_rng(0)
    full = Piece(desk_key, 2.0, 1.0, 0.0, 0.0, (m.width, m.depth, m.height))
    assert _swapped(Element("r/desk-1", "r", "desk", (), True, (full,)), rng, assets, finish) is not None
    small = Piece(desk_key, 2.0, 1.0, 0.0, 0.0, (m.width / 2, m.depth, m.height))  # every other desk is wider
    assert _swapped(Element("r/desk-1", "r", "desk", (), True, (small,)), rng, assets, finish) is None
    pc = assets.model(finish.model("computer"))
    on_top = Piece(finish.model("computer"), 2.0, 1.05, full.top, 0.0, (pc.width, pc.depth, pc.height))
    for _ in range(5):  # a desk with a computer on it keeps its model; the computer may change
        e = _swapped(Element("r/desk-1", "r", "desk", (), True, (full, on_top)), rng, assets, finish)
        assert e is not None and e.pieces[0] == full and e.pieces[1].model != on_top.model


def test_the_world_credits_every_asset_it_uses(world):
    assets = load_assets()
    credits = world_credits(world, assets)
    used = {p.model for p in world.pieces()}
    keyed = {f"{c.library}:{c.id}" for c in credits if c.kind == "model"}
    assert used <= keyed
    assert all(c.licence == assets.libraries[c.library].licence for c in credits)
    summary = world_summary(world)
    assert summary["style"] == "catalog" and {lib["name"] for lib in summary["libraries"]} == set(assets.libraries)
    assert len(summary["assets"]) == len(credits) and any(c["kind"] == "texture" for c in summary["assets"])


def test_a_world_with_assets_renders_identically_twice_and_differs_by_seed(fixture_assets):
    from topobench_sim.render import camera_model
    from topobench_sim.render.pyrender_backend import PyrenderRenderer
    from topobench_sim.render.surfaces import _KEPT

    poses = np.array([[4.0, 6.0, 1.3, 0.0], [10.0, 6.0, 1.3, math.pi / 2], [2.0, 9.0, 1.3, -1.0]])
    a = build_world(_recipe())
    cam = camera_model(a.recipe.camera)
    first = PyrenderRenderer(a, Condition("dusk", moved=0.3, clutter=3, seed=2), cam).render(poses)
    _KEPT.clear()  # bake again from scratch
    again = PyrenderRenderer(build_world(_recipe()), Condition("dusk", moved=0.3, clutter=3, seed=2), cam).render(poses)
    assert all(x.tobytes() == y.tobytes() for x, y in zip(first, again))
    assert all(x.std() > 5 for x in first)  # pictures, not blanks
    other = PyrenderRenderer(build_world(_recipe(seed=6)), Condition("dusk"), cam).render(poses)
    assert any(x.tobytes() != y.tobytes() for x, y in zip(first, other))


@pytest.mark.parametrize("lens", ["pinhole", "fisheye"])
def test_culling_hides_only_what_no_view_could_see(fixture_assets, lens):
    from dataclasses import replace

    from topobench_sim.render import camera_model
    from topobench_sim.render.lens import Lens
    from topobench_sim.render.pyrender_backend import PyrenderRenderer

    class Everything(PyrenderRenderer):
        def _cull(self, *args) -> None:  # the reference: every chunk drawn in every view
            for _, node in self.chunks:
                node.mesh.is_visible = True

    world = build_world(_recipe())
    spec = world.recipe.camera if lens == "pinhole" else replace(world.recipe.camera, lens=Lens("fisheye", 185, circle=1.1))
    cam = camera_model(spec)
    poses = np.array([[x, y, 1.3, yaw] for x, y in ((3.0, 6.0), (12.0, 6.0), (20.0, 3.0)) for yaw in (0.0, 2.0, -2.5)])
    culled = PyrenderRenderer(world, Condition("day"), cam)
    assert len(culled.chunks) > 1
    hidden = 0
    for x, y, z, yaw in poses:
        for view in culled.views:
            culled._cull(x, y, z, yaw, view)
            hidden += sum(not node.mesh.is_visible for _, node in culled.chunks)
    assert hidden > 0  # culling does leave chunks out
    for a, b in zip(culled.render(poses), Everything(world, Condition("day"), cam).render(poses)):
        assert np.array_equal(a, b)


def _box_gap(a: np.ndarray, b: np.ndarray) -> float:
    """Distance between the bounding rectangles of two footprints (0 where they meet)."""
    dx = max(a[:, 0].min() - b[:, 0].max(), b[:, 0].min() - a[:, 0].max(), 0.0)
    dy = max(a[:, 1].min() - b[:, 1].max(), b[:, 1].min() - a[:, 1].max(), 0.0)
    return math.hypot(dx, dy)


def test_no_furniture_stands_in_front_of_a_window(world):
    windows = [p for e in world.elements if e.kind == "window" for p in e.pieces]
    assert windows
    for e in world.elements:
        if e.kind in ("door", "window", "light"):
            continue
        for p in e.pieces:  # on any wall, a corner's neighbour included; a radiator under the sill is fine
            for w in windows:
                fp, wp = p.footprint(), w.footprint()
                across = 0 if np.ptp(wp[:, 0]) < np.ptp(wp[:, 1]) else 1  # the axis through the wall
                lo, hi = wp.min(axis=0), wp.max(axis=0)
                lo[across] -= 0.25
                hi[across] += 0.25  # the space in front of the window, at its height
                inside = (fp.min(axis=0) < hi).all() and (lo < fp.max(axis=0)).all()
                assert not (inside and p.z < w.top and w.z < p.top), (e.id, p.model)


def test_moved_objects_and_clutter_keep_to_their_rooms_and_off_the_route(world):
    import cv2

    from topobench_sim.world.conditions import apply_condition
    from topobench_sim.world.layouts import RES

    corridor = max((r for r in world.plan.regions if r.kind == "corridor"), key=lambda r: r.width * r.depth)
    cx, cy = corridor.center
    if corridor.width >= corridor.depth:
        xs = np.arange(corridor.x0 + 0.4, corridor.x1 - 0.4, 0.5)
        route = np.column_stack([xs, np.full(len(xs), cy)])
    else:
        ys = np.arange(corridor.y0 + 0.4, corridor.y1 - 0.4, 0.5)
        route = np.column_stack([np.full(len(ys), cx), ys])
    before = {e.id: e for e in world.elements}
    out = apply_condition(world.elements, Condition("day", moved=1.0, clutter=10, seed=3), world.plan.regions,
                          "clutter", world, route)
    moved = [e for e in out if e.id in before and e != before[e.id]]
    clutter = [e for e in out if e.kind == "clutter"]
    assert moved and len(clutter) >= 5
    floor = [(e.id, p.footprint()) for e in out for p in e.pieces if p.z < 1.0 and e.kind not in ("door", "window", "light")]
    for e in moved + clutter:
        r = world.plan.region(e.region)
        for p in e.pieces:
            fp = p.footprint()
            assert r.x0 - 1e-6 <= fp[:, 0].min() and fp[:, 0].max() <= r.x1 + 1e-6, e.id
            assert r.y0 - 1e-6 <= fp[:, 1].min() and fp[:, 1].max() <= r.y1 + 1e-6, e.id
            poly = fp.astype(np.float32).reshape(-1, 1, 2)
            gap = min(-cv2.pointPolygonTest(poly, (float(x), float(y)), True) for x, y in route)
            assert gap >= 0.45 - 1e-6, (e.id, gap)  # the robot's path stays clear
            if p.z < 1.0:
                assert all(other == e.id or _box_gap(fp, g) > 0 for other, g in floor), e.id
    for e in clutter:
        x, y = e.pieces[0].footprint().mean(axis=0)
        assert world.free[int(y / RES), int(x / RES)], e.id


def test_an_export_has_the_triangles_the_renderer_draws_without_baking_them(world):
    from topobench_sim.render.surfaces import geometry, surfaces

    drawn = surfaces(world, Condition("day")).batches
    exported = geometry(world, Condition("day"))
    assert sorted(drawn) == sorted(exported)
    for name, b in drawn.items():
        assert np.array_equal(b.positions, exported[name].positions) and np.array_equal(b.faces, exported[name].faces)


def test_the_renderer_draws_each_visit_under_its_own_clouds(world):
    """What a render draws of the outdoors: the sky's texture shifted by the condition's seed (the
    map tour's and a test tour's seeds differ), the ground's the same for every visit."""
    from topobench_sim.render.surfaces import geometry

    one, other = (geometry(world, Condition("day", seed=s)) for s in (2026, 2027))
    shift = one["sky"].uvs - other["sky"].uvs
    assert np.abs(shift).max() > 1e-3 and np.ptp(shift, axis=0).max() < 1e-4
    assert np.array_equal(one["ground"].uvs, other["ground"].uvs)
