"""Mining real (here: rendered) traversals by the reference rules, through the window kernel: the
revisit and the twin-induced A.O. case are found; a revisit under a strong change of appearance is
never typed novel; A.O. cases derived by deleting the overlap are novel; every case re-checks."""

import numpy as np
import pytest

from topobench_sim.ambiguity.mining import Track, derive_novel, keyframes_by_similarity, measure_windows
from topobench_sim.ambiguity.window import NOVEL, REVISIT, Poses, nearest_mapping_distance
from topobench_sim.check import check_split
from topobench_sim.io.split import read_split
from topobench_sim.io.traversal import read_frames
from topobench_sim.mine import mine
from topobench_sim.records import MeasureParams
from topobench_sim.render.traversal import write_rendered_traversal
from topobench_sim.routes import RouteSpec, plan_route
from topobench_sim.world import Condition, GeodesicOracle, SceneRecipe, TwinSpec, build_world
from tests.conftest import plain_camera

# The typing model at 70×98: the rules are what these tests are about, and it costs a third of the default.
SMALL = "dinov2s-b6-vlad-small"


def test_keyframes_are_kept_when_similarity_drops_to_threshold():
    d = np.array([[1.0, 0.0], [0.9, np.sqrt(1 - 0.81)], [0.8, 0.6], [0.0, 1.0]])
    # 1·0.9 = 0.9 > 0.8 (dropped); 1·0.8 = 0.8 ≤ 0.8 (kept); then 0.8·0 + 0.6·1 = 0.6 (kept).
    assert keyframes_by_similarity(d, 0.8).tolist() == [0, 2, 3]


def _track(name, xy, desc):
    xy = np.asarray(xy, float)
    s = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(xy, axis=0), axis=1))]
    return Track(name, np.arange(len(xy)), Poses(xy, np.zeros(len(xy))), s, desc)


def _corridor_revisit(first: int, seed: int):
    """A map corridor of 40 keyframes 0.5 m apart whose keyframes 30–39 look like `first`…`first`+9,
    and a test that revisits those ten: (map, test, the one kidnapped candidate window)."""
    rng = np.random.default_rng(seed)
    places = rng.normal(size=(40, 16))
    seen = slice(first, first + 10)
    places[30:] = places[seen] + 0.05 * rng.normal(size=(10, 16))
    unit = lambda x: x / np.linalg.norm(x, axis=1, keepdims=True)  # noqa: E731
    xy = np.stack([0.5 * np.arange(40), np.zeros(40)], axis=1)
    mapt = _track("map", xy, unit(places))
    test = _track("test", xy[seen], unit(places[seen] + 0.1 * rng.normal(size=(10, 16))))
    both = np.concatenate([xy, xy[seen]])
    route = np.linalg.norm(both[:, None] - both[None], axis=2)
    (cand,) = measure_windows(mapt, test, route, MeasureParams(), plan=_kidnapped())
    return mapt, test, cand


def test_derived_a_o_window_deletes_the_overlap_and_is_novel():
    # The test revisits keyframes 5–14. Deleting every mapping keyframe within 3 m of the window
    # leaves the look-alikes at 30–39, so the derived window is novel and aliased.
    mapt, test, cand = _corridor_revisit(5, seed=0)
    assert cand.verdict.kind == REVISIT and cand.type == "A+P"  # the look-alikes at 30–39 alias it
    derived = derive_novel(cand, mapt, test, MeasureParams())
    assert derived is not None and derived.derived and derived.type == "A.O." and derived.case_id.endswith("-ao")
    assert derived.verdict.kind == NOVEL
    kept = np.array(derived.map_keys)
    assert (nearest_mapping_distance(test.poses, mapt.poses.take(kept)) > 3.0).all()
    assert set(range(30, 40)) <= set(kept.tolist()) and not set(range(0, 21)) & set(kept.tolist())
    assert (np.diff(kept) == 1).all()  # one contiguous piece of the map: no hole for odometry to show


def test_derived_map_is_the_longest_piece_left_not_one_with_a_hole():
    # The test revisits the middle of the corridor (keyframes 12–21): deleting the overlap leaves a
    # short piece before it and a long one after; the derived map is the long piece alone.
    mapt, test, cand = _corridor_revisit(12, seed=1)
    derived = derive_novel(cand, mapt, test, MeasureParams())
    assert derived is not None and derived.verdict.kind == NOVEL
    # Left after deleting within 3 m of x ∈ [6, 10.5]: keyframes 0–5 (x < 3) and 28–39 (x > 13.5).
    assert list(derived.map_keys) == list(range(28, 40))


def _kidnapped():
    from topobench_sim.ambiguity.mining import WindowPlan

    return WindowPlan(stride=2, variants=("kidnapped",))


@pytest.fixture(scope="module")
def twin_world():
    recipe = SceneRecipe(name="twin-corridor", layout="corridor", size=(24.0, 10.0), seed=3, rooms=6,
                         furniture_density=0.8, camera=plain_camera(160, 120), style="procedural",
                         twins=(TwinSpec("room-0", "room-4", 1.0),))
    world = build_world(recipe)
    return world, GeodesicOracle(world.free)


MAP_TOUR = ("corridor-0", "room-0", "corridor-0", "room-1", "corridor-1", "room-2", "corridor-1", "room-3")


@pytest.fixture(scope="module")
def mined(tmp_path_factory, twin_world):
    # The map covers the west two thirds (x < 16 m); the test revisits room 0, then walks east into
    # room 4, which the map never saw but which is a twin of room 0.
    tmp = tmp_path_factory.mktemp("mine")
    world, oracle = twin_world
    write_rendered_traversal(world, plan_route(world, oracle, RouteSpec(MAP_TOUR, spacing=0.5, seed=1)),
                             Condition("day"), tmp / "map")
    t = plan_route(world, oracle, RouteSpec(("corridor-1", "corridor-0", "room-0", "corridor-0", "corridor-2", "room-4"),
                                            spacing=0.5, seed=2))
    # A dimmer day: at dusk the identical twin (seen from other viewpoints, 160×120) falls below τ_a under
    # the VPR typing model, as a real twin under other light may; this test is about the twin aliasing.
    write_rendered_traversal(world, t, Condition("day", intensity=0.9), tmp / "test")
    # All test roles: this small split is about what the windows are (roles are tested on their own).
    split = mine(tmp / "map", [tmp / "test"], tmp / "split", plan=_kidnapped(), val_share=0.0, progress=False,
                 model=SMALL)
    return world, split, tmp / "split"


def _region_of(world, split_dir, case):
    fr = read_frames(split_dir / "traversals" / case.test.traversal / "frames.csv")[case.test.frames[-1]]
    return world.region_at(fr.x, fr.y).id


def test_finds_the_revisit_of_room_0(mined):
    world, split, split_dir = mined
    revisits = [c for c in split.cases if c.type in ("A+P", "P.O.") and _region_of(world, split_dir, c) == "room-0"]
    assert revisits, [(c.id, c.type) for c in split.cases]


def test_finds_the_twin_induced_a_o_case_in_room_4(mined):
    world, split, split_dir = mined
    map_frames = read_frames(split_dir / "traversals" / "map" / "frames.csv")
    ao = [c for c in split.cases if c.type == "A.O." and not c.id.endswith("-ao")
          and _region_of(world, split_dir, c) == "room-4"]
    assert ao, [(c.id, c.type) for c in split.cases]
    # Its best distractor shows the twin's source room: inside it or at its door, looking in.
    best = max(ao, key=lambda c: c.s_minus)
    fr = map_frames[best.map.frames[best.distractor]]
    r0 = world.plan.region("room-0")
    gap = np.hypot(max(r0.x0 - fr.x, 0, fr.x - r0.x1), max(r0.y0 - fr.y, 0, fr.y - r0.y1))
    assert gap <= 1.5, (fr.x, fr.y)
    assert best.s_minus >= split.params.measure.tau_a


def test_every_mined_case_re_checks_from_poses_and_descriptors(mined):
    _, _, split_dir = mined
    assert check_split(split_dir) == []


def test_same_route_under_strong_appearance_change_gives_no_novel_window(tmp_path, twin_world):
    # The map by day; the same route at night with most objects moved and clutter added. Every test
    # keyframe revisits the map, so no window is novel: whatever is unrecognisable is no case, and the
    # only A.O. cases are those derived by deleting the overlap — each of them novel. (Here the night is
    # too changed for what is left of the map to alias it, so there may be none; the real corridor pair,
    # tests/test_real_corridor.py, has them.)
    world, oracle = twin_world
    route = plan_route(world, oracle, RouteSpec(MAP_TOUR, spacing=0.5, seed=1))
    write_rendered_traversal(world, route, Condition("day"), tmp_path / "day")
    write_rendered_traversal(world, route, Condition("night", moved=0.8, clutter=8, seed=5), tmp_path / "night")
    split = mine(tmp_path / "day", [tmp_path / "night"], tmp_path / "split", progress=False, model=SMALL)
    report = read_split(tmp_path / "split")
    assert split.cases and report.cases == split.cases
    ao = [c for c in split.cases if c.type == "A.O."]
    assert all(c.id.endswith("-ao") for c in ao), [c.id for c in ao]
    assert check_split(tmp_path / "split") == []  # novelty of every derived A.O. case, pose ground truth, roles
    day = read_frames(tmp_path / "split" / "traversals" / "day" / "frames.csv")
    night = read_frames(tmp_path / "split" / "traversals" / "night" / "frames.csv")
    for c in ao:
        kept = Poses(np.array([[day[i].x, day[i].y] for i in c.map.frames]), np.zeros(len(c.map.frames)))
        test = Poses(np.array([[night[i].x, night[i].y] for i in c.test.frames]), np.zeros(len(c.test.frames)))
        assert (nearest_mapping_distance(test, kept) > 3.0).all(), c.id


def test_verify_measures_a_mined_split_s_routes_along_the_traversal(mined, tmp_path):
    import json
    import shutil

    _, _, split_dir = mined
    copy = tmp_path / "split"
    shutil.copytree(split_dir, copy)
    lines = (copy / "cases.jsonl").read_text().splitlines()
    i = next(k for k, line in enumerate(lines) if json.loads(line)["type"] in ("A+P", "P.O."))
    case = json.loads(lines[i])
    case["route_to_gt"] = [r * 2 + 0.5 for r in case["route_to_gt"]]  # longer than |Δs|, never shorter than the line
    lines[i] = json.dumps(case)
    (copy / "cases.jsonl").write_text("\n".join(lines) + "\n")
    assert any(v.startswith(f"{case['id']}: route_to_gt[") for v in check_split(copy))
