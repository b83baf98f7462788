"""Baked light on hand-built geometry, against values worked out by hand: a ceiling light's
irradiance and its shadow, the sun's cosine and shadow, ambient occlusion at the foot of a wall,
and sky seen in the open; and inside-out faces looking the right way."""

import math

import numpy as np
import pytest

from topobench_sim.render.bake import AO_STRENGTH, bake_terms, vertex_colours
from topobench_sim.world.conditions import LIGHTING_PRESETS
from topobench_sim.world.geometry import Box, MeshBatch
from topobench_sim.world.meshes import box_batches

FLOOR = Box((0.0, 0.0, -0.025), (20.0, 20.0, 0.05), "floor")
WALL = Box((-0.55, 0.0, 1.3), (0.1, 20.0, 2.6), "wall")  # its face at x = −0.5
BLOCK = Box((3.0, 0.0, 1.5), (0.6, 0.6, 0.1), "block")  # a shelf between the lamp and (3, 0, 0)


def _points(*xyz, normal=(0.0, 0.0, 1.0)) -> MeshBatch:
    pos = np.array(xyz, np.float32)
    return MeshBatch(pos, np.tile(np.array(normal, np.float32), (len(pos), 1)), np.zeros((len(pos), 2), np.float32),
                     np.zeros((0, 3), np.int64))


def _terms(boxes, points, lamps, light="night"):
    occluders = list(box_batches(boxes).values())
    return bake_terms({"p": points}, occluders, np.array(lamps, float), LIGHTING_PRESETS[light])["p"]


def _lamp(p, lamp) -> float:
    """A ceiling light's irradiance at a floor point facing up, by the formula docs/worlds.md gives:
    (¼ + ¾ cos θ_lamp) · cos θ_surface / (d² + ¼)."""
    v = np.subtract(lamp, p)
    d = float(np.linalg.norm(v))
    cos = v[2] / d
    return (0.25 + 0.75 * cos) * cos / (d * d + 0.25)


def test_a_lamp_lights_the_floor_as_the_formula_says_and_a_shelf_shadows_it():
    lamps = [(0.0, 0.0, 2.5), (3.0, 0.0, 2.5)]
    a, b = (0.0, 0.0, 0.0), (3.0, 0.0, 0.0)
    t = _terms([FLOOR, BLOCK], _points(a, b), lamps)
    assert t.lamp[0] == pytest.approx(_lamp(a, lamps[0]) + _lamp(a, lamps[1]), rel=1e-5)  # both in sight
    assert t.lamp[1] == pytest.approx(_lamp(b, lamps[0]), rel=1e-5)  # its own lamp is behind the shelf
    assert _lamp(b, lamps[1]) > 5 * _lamp(b, lamps[0])  # (so the shadow is the difference that matters)


def test_the_sun_lights_by_its_cosine_and_a_roof_shadows_it():
    light = LIGHTING_PRESETS["day"]
    roof = Box((5.0, 5.0, 2.0), (2.0, 2.0, 0.1), "roof")
    sun = np.array([math.cos(math.radians(light.sun_elevation_deg)) * math.cos(math.radians(light.sun_azimuth_deg)),
                    math.cos(math.radians(light.sun_elevation_deg)) * math.sin(math.radians(light.sun_azimuth_deg)),
                    math.sin(math.radians(light.sun_elevation_deg))])
    under = np.array([5.0, 5.0, 2.0]) - sun * (2.0 / sun[2])  # its ray to the sun meets the roof's middle
    t = _terms([FLOOR, roof], _points((-5.0, -5.0, 0.0), tuple(under)), [], "day")
    assert t.sun[0] == pytest.approx(math.sin(math.radians(light.sun_elevation_deg)), rel=1e-6)
    assert t.sun[1] == 0.0


def test_ambient_occlusion_darkens_the_foot_of_a_wall_and_nothing_in_the_open():
    t = _terms([FLOOR, WALL], _points((-0.49, 0.0, 0.0), (5.0, 0.0, 0.0)), [])
    assert t.ao[1] == pytest.approx(1.0) and t.sky[1] == pytest.approx(1.0)  # nothing over it
    # Half the hemisphere (cosine-weighted) is the wall: open ≈ ½, so ao ≈ 1 − strength·½.
    assert t.ao[0] == pytest.approx(1 - AO_STRENGTH * 0.5, abs=0.07)
    assert t.sky[0] == pytest.approx(0.5, abs=0.1)


def test_a_face_wound_inside_out_is_lit_as_if_it_faced_outwards():
    box = Box((0.0, 0.0, 0.5), (1.0, 1.0, 1.0), "b")
    right = _terms([box], _points((0.0, 0.0, 1.0)), [(0.0, 0.0, 3.0)])
    wrong = _terms([box], _points((0.0, 0.0, 1.0), normal=(0.0, 0.0, -1.0)), [(0.0, 0.0, 3.0)])
    assert wrong.ao[0] == pytest.approx(right.ao[0]) and wrong.lamp[0] == pytest.approx(right.lamp[0])
    assert right.lamp[0] == pytest.approx(1 / (4.0 + 0.25))


def test_colours_grow_with_light_and_keep_alpha_one():
    t = _terms([FLOOR], _points((0.0, 0.0, 0.0), (8.0, 0.0, 0.0)), [(0.0, 0.0, 2.5)])
    c = vertex_colours({"p": t}, LIGHTING_PRESETS["night"])["p"]
    assert c.shape == (2, 4) and (c[:, 3] == 1).all() and (c[0, :3] > c[1, :3]).all()


def test_a_dimmer_condition_dims_the_lamps_too():
    from topobench_sim.world import Condition

    t = _terms([FLOOR], _points((0.0, 0.0, 0.0)), [(0.0, 0.0, 2.5)])
    full, half = (Condition("night", intensity=k) for k in (1.0, 0.5))
    lit = vertex_colours({"p": t}, full.resolved_lighting(), full.intensity)["p"][0, :3]
    dim = vertex_colours({"p": t}, half.resolved_lighting(), half.intensity)["p"][0, :3]
    off = vertex_colours({"p": t}, full.resolved_lighting(), 0.0)["p"][0, :3]
    # at night the lamp is nearly all the light: half the intensity is about half the linear light
    from topobench_sim.render.bake import GAMMA

    ratio = (dim ** (1 / GAMMA)) / (lit ** (1 / GAMMA))
    assert ratio == pytest.approx(np.full(3, 0.5), abs=0.08)
    assert (off < lit).all()  # lamps off: only the little that comes from outside at night


def test_at_night_the_outdoors_is_a_thousandth_of_the_days():
    """Street-lit paving against the daylit outdoors (docs/worlds.md, "The outdoors"): about 10⁻³ in
    linear light, where a moonlit sky would give 0.05 — seen through the windows, and as the light the
    windows let in: at night a room is lit by its lamps. Read through the lighting a render uses (a
    condition's resolved lighting)."""
    from topobench_sim.render.bake import GAMMA, Terms, outdoor_colours
    from topobench_sim.world import Condition

    light = {h: Condition(h).resolved_lighting() for h in ("day", "dusk", "night")}
    boxes = box_batches([Box((0.0, 0.0, 5.0), (1.0, 1.0, 1.0), "sky"), Box((0.0, 0.0, -0.1), (1.0, 1.0, 0.1), "ground")])
    linear = {h: {n: c[0, :3] ** (1 / GAMMA) for n, c in outdoor_colours(boxes, light[h]).items()} for h in light}
    for name in ("sky", "ground"):
        share = linear["night"][name].mean() / linear["day"][name].mean()
        assert 3e-4 < share < 3e-3, (name, share)
        assert linear["dusk"][name].mean() > 0.2 * linear["day"][name].mean()  # a low sun still lights the sky
    # a point by a window in the sun, with no lamp near: ambient, window light and sun alone
    by_window = {"p": Terms(np.ones(1), np.ones(1), np.zeros(1), np.ones(1))}
    inside = {h: vertex_colours(by_window, light[h])["p"][0, :3] ** (1 / GAMMA) for h in light}
    assert 3e-4 < inside["night"].mean() / inside["day"].mean() < 3e-3


def test_clouds_move_between_visits_and_the_ground_stays_put():
    """Two conditions with other seeds see the sky's texture shifted (a window's patch of cloud is no
    landmark), the same seed the same bytes; the ground's texture never moves."""
    from topobench_sim.render.surfaces import drift_clouds
    from topobench_sim.world import Condition

    outdoor = box_batches([Box((0.0, 40.0, 6.0), (80.0, 0.1, 14.0), "sky", 0.0, 12.0),
                           Box((0.0, 0.0, -0.08), (80.0, 80.0, 0.06), "ground", 0.0, 1.2)])
    a, b, a2 = (drift_clouds(outdoor, Condition("day", seed=s)) for s in (0, 1, 0))
    shift = a["sky"].uvs - b["sky"].uvs
    assert np.ptp(shift, axis=0) == pytest.approx([0.0, 0.0], abs=1e-5)  # one shift for the whole sky
    assert (np.abs(shift[0]) > 1e-3).any() and (np.abs(shift[0]) < 1.0).all()
    assert np.array_equal(a["sky"].uvs, a2["sky"].uvs)
    assert np.array_equal(a["ground"].uvs, outdoor["ground"].uvs) and np.array_equal(b["ground"].uvs, outdoor["ground"].uvs)
    assert np.array_equal(a["sky"].positions, outdoor["sky"].positions)
