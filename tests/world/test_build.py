"""Worlds: the same recipe gives the same world; twins copy their source, less so at lower fidelity."""


import numpy as np

from topobench_sim.world import SceneRecipe, TwinSpec, build_world
from topobench_sim.world.textures import KINDS, TextureSpec, make_texture


def _recipe(**kw) -> SceneRecipe:
    base = dict(name="t", layout="corridor", size=(24.0, 10.0), seed=3, rooms=6, style="procedural")
    base.update(kw)
    return SceneRecipe(**base)


def test_same_seed_same_world_other_seed_other_world():
    a, b = build_world(_recipe()), build_world(_recipe())
    assert a.structure == b.structure and a.elements == b.elements and a.materials == b.materials
    assert np.array_equal(a.free, b.free)
    c = build_world(_recipe(seed=4))
    assert c.elements != a.elements


def test_textures_are_seeded_and_differ_between_seeds():
    for kind in KINDS:
        x = make_texture(TextureSpec(kind, 1))
        assert x.dtype == np.uint8 and x.shape == (128, 128, 3)
        assert np.array_equal(x, make_texture(TextureSpec(kind, 1)))
        assert not np.array_equal(x, make_texture(TextureSpec(kind, 2)))


def _contents(world, region):
    return sorted((e.kind, tuple(b.material for b in e.boxes)) for e in world.elements if e.region == region)


def test_exact_twin_copies_materials_and_objects():
    world = build_world(_recipe(twins=(TwinSpec("room-0", "room-4", 1.0),)))
    assert world.region_materials["room-4"] == world.region_materials["room-0"]
    assert _contents(world, "room-4") == _contents(world, "room-0")
    # The copy sits in the target room, at the same place relative to it.
    src, dst = world.plan.region("room-0"), world.plan.region("room-4")
    a = sorted(b.center for e in world.elements if e.region == "room-0" for b in e.boxes)
    b = sorted(b.center for e in world.elements if e.region == "room-4" for b in e.boxes)
    np.testing.assert_allclose(np.array(b) - np.array(a), np.tile([dst.x0 - src.x0, dst.y0 - src.y0, 0], (len(a), 1)),
                               atol=1e-9)


def test_twin_across_the_corridor_is_turned_round():
    world = build_world(_recipe(twins=(TwinSpec("room-0", "room-1", 1.0),)))
    assert _contents(world, "room-1") == _contents(world, "room-0")
    dst = world.plan.region("room-1")
    for e in world.elements:
        if e.region == "room-1":
            for b in e.boxes:  # every box stays inside the target room
                fp = b.footprint()
                assert dst.x0 - 1e-6 <= fp[:, 0].min() and fp[:, 0].max() <= dst.x1 + 1e-6
                assert dst.y0 - 1e-6 <= fp[:, 1].min() and fp[:, 1].max() <= dst.y1 + 1e-6


def test_lower_fidelity_changes_more_of_the_room():
    changed = []
    for f in (1.0, 0.75, 0.5, 0.0):
        world = build_world(_recipe(twins=(TwinSpec("room-0", "room-4", f),)))
        src = {e.id.split("/")[1]: e for e in world.elements if e.region == "room-0"}
        dst = {e.id.split("/")[1]: e for e in world.elements if e.region == "room-4"}
        same = sum(1 for k, e in src.items() if k in dst and [b.material for b in dst[k].boxes] == [b.material for b in e.boxes]
                   and np.allclose([b.center for b in dst[k].boxes],
                                   [np.add(b.center, [16.0, 0.0, 0.0]) for b in e.boxes]))
        surfaces = sum(world.region_materials["room-4"][s] == world.region_materials["room-0"][s] for s in ("floor", "wall"))
        changed.append((len(src) + 2) - (same + surfaces))
    assert changed[0] == 0
    assert changed == sorted(changed) and changed[-1] > changed[1]


def _digest(world) -> str:
    """Every number and name of a procedural world, hashed (floats by their bytes)."""
    import hashlib

    h = hashlib.sha256()

    def boxes(bs):
        for b in bs:
            h.update(np.array([*b.center, *b.size, b.yaw, b.tile], np.float64).tobytes())
            h.update(b.material.encode())

    boxes(world.structure)
    for e in world.elements:
        h.update(f"{e.id}|{e.region}|{e.kind}|{e.movable}".encode())
        boxes(e.boxes)
    for name, spec in sorted(world.materials.items()):
        h.update(f"{name}={spec.kind},{spec.seed},{spec.palette}".encode())
    for rid, m in sorted(world.region_materials.items()):
        h.update(f"{rid}:{sorted(m.items())}".encode())
    h.update(np.array(world.lights, np.float64).tobytes())
    h.update(np.packbits(world.free).tobytes())
    return h.hexdigest()


def test_a_one_storey_world_and_its_routes_are_what_they_were_before_storeys_and_suites():
    # The digests of the shipped tiny world and of one route through it, computed on the commit before
    # twin suites and storeys (b67f5de): one storey builds, and routes, exactly as it did. A deliberate
    # change of how worlds are built updates them.
    import hashlib

    from topobench_sim.routes import RouteSpec, plan_route
    from topobench_sim.world import GeodesicOracle, load_recipe

    world = build_world(load_recipe("tiny-corridor"))
    assert _digest(world) == "3fe751828b6e929c5e426b85807c22bd680bef8ab68657ffd3565847931bc1d7"
    r = plan_route(world, GeodesicOracle(world.free), RouteSpec(("room-0", "corridor-2", "room-5"), 0.5, seed=3))
    route = hashlib.sha256(np.concatenate([r.xy.ravel(), r.yaw, r.s]).tobytes()).hexdigest()
    assert route == "44f8c66e5650975b4fe1c7ec6bab25a078b50f63b99efafc59d0f89a1d901f91"
