"""Scene recipes: the shipped ones load; mistakes are one line naming file and field."""

from pathlib import Path

import pytest

from topobench_sim.errors import InputError
from topobench_sim.world import build_world, load_recipe

SCENES = sorted((Path(__file__).resolve().parents[2] / "scenes").glob("*.yaml"))


def test_three_shipped_recipes_cover_three_layouts():
    layouts = {load_recipe(p).layout for p in SCENES}
    assert len(SCENES) >= 3 and layouts == {"corridor", "office", "apartment"}


@pytest.mark.parametrize("text,expected", [
    ("name: x\nlayout: corridor\nsize: [10, 8]\nseeed: 3\n", "field 'seeed': unknown field"),
    ("name: x\nlayout: tower\nsize: [10, 8]\n", "field 'layout': unknown value 'tower'"),
    ("name: x\nlayout: corridor\nsize: [3, 8]\n", "field 'size'"),
    ("name: x\nlayout: corridor\nsize: [10, 8]\ntwins: [{source: room-0, target: room-1, fidelity: 2}]\n",
     "twins[0], field 'fidelity': must be at most 1.0"),
    ("name: x\nlayout: corridor\nsize: [10, 8]\nlighting: [noon]\n", "unknown value 'noon'"),
    ("name: x\nlayout: corridor\nsize: [10, 8\n", "not valid YAML"),
])
def test_bad_recipe(tmp_path, text, expected):
    p = tmp_path / "r.yaml"
    p.write_text(text)
    with pytest.raises(InputError) as err:
        load_recipe(p)
    assert str(p) in str(err.value) and expected in str(err.value)


def test_twin_of_a_missing_region_or_a_different_size(tmp_path):
    p = tmp_path / "r.yaml"
    p.write_text("name: x\nlayout: corridor\nsize: [16, 10]\nrooms: 4\ntwins: [{source: room-0, target: room-9}]\n")
    with pytest.raises(InputError, match=r"twins\[0\].target: no region 'room-9'"):
        build_world(load_recipe(p))
    p.write_text("name: x\nlayout: corridor\nsize: [16, 10]\nrooms: 4\ntwins: [{source: room-0, target: corridor-0}]\n")
    with pytest.raises(InputError, match="twin regions must have the same size"):
        build_world(load_recipe(p))
