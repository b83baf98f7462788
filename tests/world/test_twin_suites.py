"""Twin suites: a corridor segment with the rooms off it copied as one unit with one fidelity, in the
procedural and catalog styles; and the recipe mistakes of suites and storeys, one line each naming
the file and the field."""

import numpy as np
import pytest

from topobench_sim.errors import InputError
from topobench_sim.world import SceneRecipe, TwinSpec, build_world, load_recipe

from tests.conftest import plain_camera

SUITE = TwinSpec(("corridor-0", "room-0", "room-1"), ("corridor-2", "room-4", "room-5"), 1.0)


def _recipe(**kw) -> SceneRecipe:
    base = dict(name="t", layout="corridor", size=(24.0, 10.0), seed=3, rooms=6, style="procedural",
                camera=plain_camera(64, 48))
    base.update(kw)
    return SceneRecipe(**base)


def _boxes(world, region, dx):
    """(material, centre relative to the suite's move) of every box of a region's elements."""
    return sorted((b.material, tuple(np.round(np.subtract(b.center, (dx, 0.0, 0.0)), 6)))
                  for e in world.elements if e.region == region for b in e.boxes)


def test_an_exact_suite_copies_every_region_by_one_move():
    world = build_world(_recipe(twins=(SUITE,)))
    for src, dst in SUITE.pairs:
        dx = world.plan.region(dst).x0 - world.plan.region(src).x0
        assert dx == pytest.approx(16.0)  # one translation for the whole suite
        assert world.region_materials[dst] == world.region_materials[src]
        assert _boxes(world, dst, dx) == _boxes(world, src, 0.0)
    assert any(e.region == "room-4" for e in world.elements)


def test_a_half_suite_changes_half_of_the_units_of_the_whole_suite():
    world = build_world(_recipe(twins=(TwinSpec(SUITE.source, SUITE.target, 0.5),)))
    exact = build_world(_recipe(twins=(SUITE,)))
    units = changed = 0
    for _, dst in SUITE.pairs:
        ours = {e.id: e for e in world.elements if e.region == dst}
        theirs = {e.id: e for e in exact.elements if e.region == dst}
        units += len(theirs) + 2
        changed += sum(ours.get(i) != e for i, e in theirs.items())
        changed += sum(world.region_materials[dst][s] != exact.region_materials[dst][s] for s in ("floor", "wall"))
    assert changed == round(0.5 * units)  # drawn over the suite, not per region


def test_a_suite_of_one_region_is_the_twin_it_always_was():
    one = build_world(_recipe(twins=(TwinSpec("room-0", "room-4", 0.5),)))
    listed = build_world(_recipe(twins=(TwinSpec(("room-0",), ("room-4",), 0.5),)))
    assert one.elements == listed.elements and one.region_materials == listed.region_materials


def test_a_catalog_suite_copies_asset_ids_materials_and_placements(fixture_assets):
    world = build_world(_recipe(style="catalog", size=(24.0, 12.0), seed=5, furniture_density=0.9, twins=(SUITE,)))

    def placed(region):
        r = world.plan.region(region)
        return sorted((e.kind, p.model, p.materials, round(p.x - r.x0, 6), round(p.y - r.y0, 6), round(p.yaw, 6))
                      for e in world.elements if e.region == region and e.kind not in ("door", "window", "light")
                      for p in e.pieces)

    for src, dst in SUITE.pairs:
        assert world.region_materials[dst] == world.region_materials[src]
        assert placed(dst) == placed(src)
    assert placed("room-0")


BASE = "name: x\nlayout: corridor\nsize: [24, 10]\nrooms: 6\nstyle: procedural\n"


@pytest.mark.parametrize("text,expected", [
    ("twins: [{source: [corridor-0, room-0, room-1], target: [corridor-2, room-4]}]\n",
     "twins[0], field 'target': names 2 region(s) for the 3 of source"),
    ("twins: [{source: [room-0, room-2], target: [room-2, room-4]}]\n", "room-2 is both copied and copied into"),
    ("twins: [{source: [room-0, corridor-0], target: [room-2, corridor-2]}]\n", "the suite puts corridor-0's copy at"),
    ("twins: [{source: [room-0, room-1], target: [room-4, room-2]}]\n", "the suite turns some regions and not others"),
    ("twins: [{source: [room-0, room-9], target: [room-2, room-4]}]\n", "twins[0].source[1]: no region 'room-9'"),
    ("twins: [{source: [room-0, corridor-0], target: [room-2, room-4]}]\n", "twin regions must have the same size"),
    ("storeys: 0\n", "field 'storeys': must be at least 1, got 0"),
    ("storeys: 2\n", "field 'core': missing"),
    ("core: room-1\n", "field 'core': only a building of several storeys has it"),
    ("storeys: 2\ncore: corridor-1\n", "field 'core': corridor-1 is not a room with a door of its own"),
    ("storeys: 2\ncore: room-9\n", "field 'core': no region 'room-9'"),
    ("storeys: 3\ncore: room-3\nstorey_fidelity: [1.0]\n", "field 'storey_fidelity': 1 values for 2 storeys"),
    ("storeys: 2\ncore: room-3\nstorey_height_m: 2.5\n", "field 'storey_height_m': must be at least 2.8"),
    ("storeys: 2\ncore: room-3\nunmapped: [room-4]\n", "field 'unmapped': 'room-4' names no region"),
])
def test_bad_suite_and_storey_recipes_are_one_line_naming_file_and_field(tmp_path, text, expected):
    p = tmp_path / "r.yaml"
    p.write_text(BASE + text)
    with pytest.raises(InputError) as err:
        load_recipe(p)
    line = str(err.value)
    assert line.startswith(str(p)) and expected in line and "\n" not in line


def test_a_core_that_does_not_fit_says_what_it_needs(tmp_path):
    p = tmp_path / "r.yaml"
    p.write_text("name: x\nlayout: corridor\nsize: [24, 8]\nrooms: 6\nstoreys: 2\ncore: room-3\n")
    with pytest.raises(InputError, match=r"field 'core': room-3 is 8.0 m along its door wall and 2.8 m deep, too "
                                         r"small for a core \(at least 4.9 × 2.9 m"):
        load_recipe(p)
