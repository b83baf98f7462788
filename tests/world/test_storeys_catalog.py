"""A catalog building of two storeys (the fixture libraries): the core's fittings — the car in steel
with no door leaf, window or furniture, the landing's door frame, the stair's fire door with its exit
sign — the same on both floors; the upper floor a copy of the ground floor at its fidelity."""

import pytest

from topobench_sim.world.core import CORE_ID, LIFT_ID, STAIR_ID
from topobench_sim.world.storeys import build_building

from tests.world.test_storeys import two_storeys

FIXED = ("lift-car", "lift-door", "fire-door")


def _catalog(**kw):
    return two_storeys(style="catalog", size=(24.0, 10.0), seed=5, furniture_density=0.9, **kw)


@pytest.fixture
def building(fixture_assets):
    return build_building(_catalog())


def test_the_core_is_fitted_and_the_car_holds_nothing_else(building):
    for world in building.storeys:
        kinds = {e.kind for e in world.elements if e.region == LIFT_ID}
        assert kinds == {"lift-car", "light"}  # no door leaf hung in the car, no window, no furniture
        lobby = {e.kind for e in world.elements if e.region == CORE_ID}
        assert {"lift-door", "fire-door", "door"} <= lobby
        assert not any(e.region == STAIR_ID for e in world.elements)
        assert world.region_materials[LIFT_ID]["wall"] == "lift-steel"
    assert building.car.outdoor == () and {e.kind for e in building.car.elements} == {"lift-car", "lift-door", "light"}
    assert "lift-doors" in building.car.materials


def test_an_exact_upper_floor_is_the_ground_floor_and_a_half_one_changes_half_its_units(fixture_assets):
    exact = build_building(_catalog())
    assert exact.storeys[0].elements == exact.storeys[1].elements
    half = build_building(_catalog(storey_fidelity=(0.5,)))
    a = {e.id: e for e in half.storeys[0].elements}
    b = {e.id: e for e in half.storeys[1].elements}
    assert set(a) == set(b)  # nothing dropped: a unit that cannot change passes its turn
    kept = ("door", "window", "light") + FIXED  # the building's fixtures and the core: not the suite's units
    items = [i for i, e in a.items() if e.kind not in kept and e.region != LIFT_ID]
    assert all(a[i] == b[i] for i, e in a.items() if e.kind in FIXED)
    regions = [r.id for r in half.plan.regions if r.id != LIFT_ID]
    m0, m1 = half.storeys[0].region_materials, half.storeys[1].region_materials
    changed = sum(a[i] != b[i] for i in items) + sum(m0[r][s] != m1[r][s] for r in regions for s in ("floor", "wall"))
    assert changed == round(0.5 * (len(items) + 2 * len(regions)))
