"""`topobench generate` on a two-storey building whose unmapped wing is the whole upper floor: the map
is made downstairs, the test tour rides the lift upstairs (the robot took the lift to the wrong
floor) — A.O. windows that look mapped — and revisits downstairs; verify rebuilds the building and
measures route distances through the lift afresh."""

import json

import numpy as np
import pytest

from topobench_sim.check import verify_split
from topobench_sim.io.split import read_split
from topobench_sim.io.traversal import read_frames

from tests.conftest import topobench as run

SCENE = """name: tiny-storeys
layout: corridor
size: [16, 9]
seed: 4
rooms: 4
furniture_density: 0.8
camera: {width: 64, height: 48, fov_deg: 75, height_m: 1.3, lens: {kind: pinhole}, effects: off}
style: procedural
storeys: 2
core: room-3
unmapped: ["s1/*"]
"""
RECIPE = """name: tiny-storeys
seed: 3
scenes: [{scene}]
cases: {{A+P: 1, P.O.: 1, A.O.: 2}}
max_rounds: 1
whitening_dim: 8
test_conditions: [{{lighting: dusk}}]
model: dinov2s-b6-vlad-small
mapping_model: seqslam
"""
H, CAM = 3.9, 1.3


@pytest.fixture(scope="module")
def storey_split(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("storeys")
    (tmp / "scene.yaml").write_text(SCENE)
    (tmp / "gen.yaml").write_text(RECIPE.format(scene=tmp / "scene.yaml"))
    r = run("generate", tmp / "gen.yaml", "--out", tmp / "split", "--quiet")
    assert r.returncode == 0, r.stderr
    return tmp / "split"


@pytest.mark.slow
def test_the_test_tour_rides_to_the_unmapped_floor_and_its_windows_look_mapped(storey_split):
    split = read_split(storey_split)
    test = read_frames(storey_split / "traversals" / "tiny-storeys-dusk" / "frames.csv")
    mapping = read_frames(storey_split / "traversals" / "tiny-storeys-map" / "frames.csv")
    z = np.array([f.z for f in test])
    assert {f.z for f in mapping} == {CAM}  # the map is made on the ground floor
    assert np.isclose(z, CAM).any() and np.isclose(z, CAM + H).any()  # the test tour is on both
    riding = (z > CAM + 1e-6) & (z < CAM + H - 1e-6)
    assert riding.sum() >= 3 and np.all(np.diff([f.t for f in test]) > 0)
    mxy = np.array([[f.x, f.y] for f in mapping])
    upstairs = [c for c in split.cases if c.type == "A.O." and all(np.isclose(test[i].z, CAM + H) for i in c.test.frames)]
    assert upstairs, [c.id for c in split.cases]
    for c in upstairs:  # right above mapped places: the same x, y, another place
        txy = np.array([[test[i].x, test[i].y] for i in c.test.frames])
        assert np.min(np.linalg.norm(txy[:, None] - mxy[None], axis=2), axis=1).min() <= 1.5
        assert all(j >= c.n_mapping for g in c.gt for j in g)  # no mapping keyframe shows its place
    downstairs = [c for c in split.cases if c.is_revisit]
    assert downstairs and all(np.isclose(test[i].z, CAM) for c in downstairs for i in c.test.frames[-1:])


@pytest.mark.slow
def test_verify_rebuilds_the_building_and_measures_routes_through_the_lift(storey_split, tmp_path):
    lines, ok = verify_split(storey_split)
    assert ok and "routes measured afresh: no violations" in lines[-1], lines
    report = json.loads((storey_split / "generation" / "report.json").read_text())
    assert report["windows"].get("A.O.", 0) > 0


@pytest.fixture(scope="module")
def driven_split(tmp_path_factory):
    """The same building and recipe with its test tour driven as a second robot would, its camera 0.5 m up."""
    tmp = tmp_path_factory.mktemp("driven-storeys")
    (tmp / "scene.yaml").write_text(SCENE)
    (tmp / "gen.yaml").write_text(RECIPE.format(scene=tmp / "scene.yaml") + "test_motion: {camera_height: 0.5}\n")
    r = run("generate", tmp / "gen.yaml", "--out", tmp / "split", "--quiet")
    assert r.returncode == 0, r.stderr
    return tmp / "split"


@pytest.mark.slow
def test_a_driven_test_tour_rides_on_to_the_other_floor_and_verify_re_derives_every_case(driven_split):
    test = read_frames(driven_split / "traversals" / "tiny-storeys-dusk" / "frames.csv")
    z, t = np.array([f.z for f in test]), np.array([f.t for f in test])
    walking = np.isclose(z, 0.5) | np.isclose(z, 0.5 + H)
    assert np.isclose(z, 0.5).any() and np.isclose(z, 0.5 + H).any() and (~walking).sum() >= 3  # and a ride
    both = walking[1:] & walking[:-1]
    assert np.allclose(np.diff(t)[both], 1.0)  # one keyframe a second while it walks, on either floor
    lines, ok = verify_split(driven_split)
    assert ok and "with their difficulty factors" in lines[-1] and "routes measured afresh: no violations" in lines[-1], lines
    split = read_split(driven_split)
    assert split.recipe["test_motion"]["camera_height"] == 0.5
    gaps = [c.factors.viewpoint_gap for c in split.cases if c.is_revisit and c.factors.viewpoint_gap is not None]
    assert gaps and all(g.lateral_m < 1.5 for g in gaps)  # horizontal: the camera's 0.8 m drop is no sideways step
