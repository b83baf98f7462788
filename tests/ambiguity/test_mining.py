"""Mining, on two rendered traversals of one world: the revisit and the twin-induced A.O. case are found."""


import numpy as np
import pytest

from topobench_sim.ambiguity.mining import delete_overlap, ground_truth, keyframes_by_similarity
from topobench_sim.ambiguity.rederive import rederive
from topobench_sim.io.descriptors import read_descriptors
from topobench_sim.io.split import read_split
from topobench_sim.mine import mine
from topobench_sim.render.traversal import write_rendered_traversal
from topobench_sim.routes import RouteSpec, plan_route
from topobench_sim.world import CameraSpec, Condition, GeodesicOracle, SceneRecipe, TwinSpec, build_world


def test_ground_truth_needs_position_heading_and_similarity():
    test_xy, test_yaw = np.array([[0.0, 0.0]]), np.array([0.0])
    map_xy = np.array([[1.0, 0.0], [0.5, 0.0], [0.0, 2.0], [0.2, 0.0]])
    map_yaw = np.array([0.3, np.pi, 0.0, 1.5])
    assert ground_truth(test_xy, test_yaw, map_xy, map_yaw) == [(0, 3)]
    sim = np.array([[0.2, 0.9, 0.9, 0.6]])
    assert ground_truth(test_xy, test_yaw, map_xy, map_yaw, sim=sim, t2=0.5) == [(3,)]


def test_keyframes_are_kept_when_similarity_drops_to_threshold():
    d = np.array([[1.0, 0.0], [0.9, np.sqrt(1 - 0.81)], [0.8, 0.6], [0.0, 1.0]])
    # 1·0.9 = 0.9 > 0.8 (dropped); 1·0.8 = 0.8 ≤ 0.8 (kept); then 0.8·0 + 0.6·1 = 0.6 (kept).
    assert keyframes_by_similarity(d, 0.8).tolist() == [0, 2, 3]


def test_delete_overlap_removes_members_and_their_halo():
    x = np.arange(10.0)
    route = np.abs(x[:, None] - x[None])
    keep = delete_overlap(np.arange(10), [(4,), (5,)], route, halo=2.0)
    assert keep.tolist() == [0, 1, 8, 9]


@pytest.fixture(scope="module")
def mined(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("mine")
    recipe = SceneRecipe(name="twin-corridor", layout="corridor", size=(24.0, 10.0), seed=3, rooms=6,
                         furniture_density=0.8, camera=CameraSpec(160, 120, 75.0, 1.3),
                         twins=(TwinSpec("room-0", "room-4", 1.0),))
    world = build_world(recipe)
    oracle = GeodesicOracle(world.free)
    tour = ("corridor-0", "room-0", "corridor-0", "room-1", "corridor-1", "room-2", "corridor-1", "room-3",
            "corridor-2", "room-5")
    m = plan_route(world, oracle, RouteSpec(tour, spacing=0.5, seed=1))
    write_rendered_traversal(world, m, Condition("day"), tmp / "map")
    t = plan_route(world, oracle, RouteSpec(("corridor-1", "corridor-0", "room-0", "corridor-0", "corridor-2", "room-4"),
                                            spacing=0.5, seed=2))
    write_rendered_traversal(world, t, Condition("dusk", intensity=0.9), tmp / "test", seed=2)
    split = mine(tmp / "map", [tmp / "test"], tmp / "split", variants=("kidnapped",), progress=False)
    return world, split, tmp / "split"


def _region_of(world, split_dir, case):
    from topobench_sim.io.traversal import read_frames

    fr = read_frames(split_dir / "traversals" / case.test.traversal / "frames.csv")[case.test.frames[-1]]
    return world.region_at(fr.x, fr.y).id


def test_finds_the_revisit_of_room_0(mined):
    world, split, split_dir = mined
    revisits = [c for c in split.cases if c.type in ("A+P", "P.O.") and _region_of(world, split_dir, c) == "room-0"]
    assert revisits, [(c.id, c.type) for c in split.cases]


def test_finds_the_twin_induced_a_o_case_in_room_4(mined):
    world, split, split_dir = mined
    from topobench_sim.io.traversal import read_frames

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
    assert best.s_minus >= split.params.tau_a


def test_mined_types_rederive_from_the_split_alone(mined):
    _, _, split_dir = mined
    split = read_split(split_dir)
    desc = {n: read_descriptors(split_dir, split.params.model, n)[0] for n in ("map", "test")}
    for c in split.cases:
        assert rederive(c, desc, split.params).type == c.type, c.id
