"""The texture atlas: cells wrap like REPEAT, a world draws in one call a page, and its frames stay
within a stated tolerance of the per-material renderer on every shipped scene, byte-stable."""

from collections import OrderedDict
from pathlib import Path

import numpy as np
import pytest

from topobench_sim.render import atlas, camera_model
from topobench_sim.render import pyrender_backend as backend
from topobench_sim.render.pyrender_backend import PyrenderRenderer
from topobench_sim.routes import RouteSpec, plan_route
from topobench_sim.world import Condition, GeodesicOracle, SceneRecipe, build_world, load_recipe
from topobench_sim.world.geometry import merge_by_material
from topobench_sim.world.meshes import concat
from topobench_sim.world.textures import KINDS, SIZE, TextureSpec, make_texture
from tests.conftest import plain_camera

SCENES = sorted((Path(__file__).resolve().parents[2] / "scenes").glob("*.yaml"))
# Atlas against per-material frames, per image and colour channel, in grey levels (docs/worlds.md).
MEAN_ABS_MAX, P99_MAX, ABS_MAX = 0.05, 1, 4


def _tiny(seed: int = 2, size=(12.0, 8.0)):
    return build_world(SceneRecipe(name="tiny", layout="corridor", size=size, seed=seed, rooms=4,
                                   camera=plain_camera(64, 48), style="procedural"))


def _route_poses(world, n: int) -> np.ndarray:
    """`n` poses spread along a route from the first region to the last."""
    regions = [r.id for r in world.plan.regions]
    route = plan_route(world, GeodesicOracle(world.free), RouteSpec((regions[0], regions[-1]), spacing=0.4))
    pick = np.linspace(0, len(route.xy) - 1, n).round().astype(int)
    return np.column_stack([route.xy[pick], np.full(n, 1.3), route.yaw[pick]])


def _gl_view(page: atlas.AtlasPage, name: str) -> np.ndarray:
    """The CELL×CELL block of `name` as OpenGL addresses it (row 0 at the bottom)."""
    cx, cy = page.cells[name]
    return page.image[::-1][cy * atlas.CELL:(cy + 1) * atlas.CELL, cx * atlas.CELL:(cx + 1) * atlas.CELL]


def _assert_within_tolerance(atlas_frames: list[np.ndarray], reference: list[np.ndarray]) -> None:
    """Each atlas frame within the stated tolerance of its per-material frame."""
    for a, b in zip(atlas_frames, reference, strict=True):
        d = np.abs(a.astype(np.int16) - b.astype(np.int16))
        assert d.mean() <= MEAN_ABS_MAX and np.percentile(d, 99) <= P99_MAX and d.max() <= ABS_MAX, \
            (d.mean(), np.percentile(d, 99), d.max())


@pytest.fixture
def fresh_caches(monkeypatch):
    """Atlas caches emptied for the test (and restored after)."""
    monkeypatch.setattr(backend, "_PAGES", OrderedDict())
    monkeypatch.setattr(backend, "_TEXTURES", OrderedDict())


def test_a_cell_is_its_texture_repeated_around_itself():
    tex = make_texture(TextureSpec("poster", 3))
    gl = atlas.wrapped_cell(tex)[::-1]
    y, x = np.mgrid[0:atlas.CELL, 0:atlas.CELL]
    assert np.array_equal(gl, tex[::-1][(y - atlas.PAD) % SIZE, (x - atlas.PAD) % SIZE])


def test_pages_hold_every_texture_in_order_and_split_when_full(monkeypatch):
    textures = {f"m{i:02d}": make_texture(TextureSpec(KINDS[i % len(KINDS)], i)) for i in range(11)}
    (page,) = atlas.pack_atlas(textures)
    assert len(set(page.cells.values())) == 11 and page.image.shape[0] % atlas.CELL == 0
    for name, tex in textures.items():
        assert np.array_equal(_gl_view(page, name), atlas.wrapped_cell(tex)[::-1])
        lo = (np.array(page.cells[name]) * atlas.CELL + atlas.PAD) / np.array(page.image.shape[1::-1])
        np.testing.assert_allclose(page.origin(name), lo)
    monkeypatch.setattr(atlas, "MAX_PAGE_CELLS", 2)
    pages = atlas.pack_atlas(textures)
    assert [list(p.cells) for p in pages] == [list(textures)[i:i + 4] for i in range(0, 11, 4)]


def test_page_batches_keep_the_per_material_geometry_and_its_order():
    world = _tiny()
    batches = merge_by_material(world.boxes())
    pages = atlas.pack_atlas({n: make_texture(s) for n, s in sorted(world.materials.items())})
    colours = {m: np.full((len(b.positions), 4), i, np.float32) for i, (m, b) in enumerate(batches.items())}
    ((index, batch, origins, cols),) = atlas.page_batches(batches, pages, colours)
    ref = concat(list(batches.values()))
    for field in ("positions", "normals", "uvs", "faces"):
        assert np.array_equal(getattr(batch, field), getattr(ref, field)), field
    per_vertex = np.concatenate([np.repeat(pages[0].origin(m)[None], len(b.positions), 0) for m, b in batches.items()])
    assert index == 0 and np.array_equal(origins, per_vertex.astype(np.float32))
    assert np.array_equal(cols, np.concatenate(list(colours.values())))  # each vertex keeps its colour


def test_the_mesh_shader_patch_fits_pyrenders_shader_or_says_why():
    import pyrender

    text = (Path(pyrender.__file__).parent / "shaders" / "mesh.frag").read_text()
    patched = atlas.patch_mesh_frag(text)
    assert atlas.SAMPLE_CALL not in patched and "atlas_base_colour(uv_0)" in patched
    with pytest.raises(RuntimeError, match="mesh.frag changed"):
        atlas.patch_mesh_frag("void main() {}")


@pytest.mark.parametrize("path", SCENES, ids=[p.stem for p in SCENES])
def test_atlas_frames_match_the_per_material_renderer(path):
    recipe = load_recipe(path)
    world = build_world(recipe)
    cam = camera_model(recipe.camera)
    condition = Condition("dusk", moved=0.3, clutter=3, seed=1)  # moved objects and clutter's material too
    new = PyrenderRenderer(world, condition, cam)
    assert all(len(m.primitives) == 1 for m in new.scene.meshes)  # one draw call a chunk of the world
    poses = _route_poses(world, 4)
    _assert_within_tolerance(new.render(poses), PyrenderRenderer(world, condition, cam, batching="per-material").render(poses))


def test_several_pages_draw_what_one_page_draws(monkeypatch, fresh_caches):
    world = _tiny()
    cam = camera_model(world.recipe.camera)
    poses = _route_poses(world, 3)
    one = PyrenderRenderer(world, Condition("dusk"), cam).render(poses)
    monkeypatch.setattr(atlas, "MAX_PAGE_CELLS", 2)
    monkeypatch.setattr(backend, "_PAGES", OrderedDict())
    monkeypatch.setattr(backend, "_TEXTURES", OrderedDict())
    paged = PyrenderRenderer(world, Condition("dusk"), cam)
    assert sum(len(m.primitives) for m in paged.scene.meshes) > 1
    _assert_within_tolerance(paged.render(poses), one)
    _assert_within_tolerance(paged.render(poses), PyrenderRenderer(world, Condition("dusk"), cam, batching="per-material").render(poses))


def test_atlas_frames_are_the_same_bytes_after_other_worlds_and_atlases(fresh_caches):
    world, other = _tiny(), _tiny(seed=9)
    cam = camera_model(world.recipe.camera)
    poses = _route_poses(world, 3)
    first = PyrenderRenderer(world, Condition("day"), cam)
    a = first.render(poses)
    PyrenderRenderer(other, Condition("day"), cam).render(poses[:1])  # the context drops the first atlas
    PyrenderRenderer(_tiny(seed=5), Condition("day"), cam).render(poses[:1])  # and the cache forgets it
    for x, y, z in zip(a, first.render(poses), PyrenderRenderer(world, Condition("day"), cam).render(poses)):
        assert x.tobytes() == y.tobytes() == z.tobytes()


def test_the_reference_path_is_pyrenders_own_shading():
    world = _tiny()
    cam = camera_model(world.recipe.camera)
    poses = _route_poses(world, 2)
    ours = PyrenderRenderer(world, Condition("dusk"), cam, batching="per-material").render(poses)
    plain = backend._offscreen(cam.intrinsics.width, cam.intrinsics.height)  # pyrender's shaders, unpatched
    theirs = PyrenderRenderer(world, Condition("dusk"), cam, batching="per-material").render_in(plain, poses)
    assert all(a.tobytes() == b.tobytes() for a, b in zip(ours, theirs))


def test_reading_back_colour_alone_gives_the_bytes_of_pyrenders_full_read_back():
    world = _tiny()
    r = PyrenderRenderer(world, Condition("night"), camera_model(world.recipe.camera))
    poses = _route_poses(world, 3)
    colour_only = r.render(poses)
    with_depth, depths = r.render(poses, depth=True)  # pyrender's own read-back: colour and depth
    assert all(a.tobytes() == b.tobytes() for a, b in zip(colour_only, with_depth, strict=True))
    assert all(d.shape == a.shape[:2] and (d > 0).any() for d, a in zip(depths, with_depth))


def test_a_procedural_night_is_lit_by_its_lamps():
    """The procedural style hands pyrender the preset's ambient and moon unbaked: at night they are
    a few thousandths of the day's, as what the catalog style bakes is (docs/worlds.md, "The outdoors"),
    and the lamps are left to light the rooms."""
    world = _tiny()
    cam = camera_model(world.recipe.camera)
    day, night = (PyrenderRenderer(world, Condition(h), cam) for h in ("day", "night"))
    assert np.mean(night.scene.ambient_light) / np.mean(day.scene.ambient_light) < 5e-3
    sun = {r: next(iter(r.scene.get_nodes(name="sun"))).light.intensity for r in (day, night)}
    assert sun[night] / sun[day] < 5e-3
    assert night.lamps and night.lamps[0].light.intensity > day.lamps[0].light.intensity
