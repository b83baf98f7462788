"""Two storeys built to one plan (DESIGN §3: the same x, y on another storey is another place): a test
walk on the upper floor, right above the mapped corridor and looking exactly like it, is no ground
truth and novel — for the window kernel, for mining (windows and derived A.O. windows), for verify's
re-check of a stored case and for roles. In the plane alone it would have been a revisit."""

from dataclasses import replace

import numpy as np

from topobench_sim.ambiguity.mining import Track, WindowPlan, derive_novel, measure_windows, travel_route
from topobench_sim.ambiguity.roles import block_roles, RoleWindow
from topobench_sim.ambiguity.window import NOVEL, REVISIT, Poses, ground_truth, judge_window, nearest_mapping_distance
from topobench_sim.check import check_case, check_roles
from topobench_sim.records import Case, MeasureParams, SeqRef, SplitParams

P = MeasureParams(L=4)
H, CAM = 3.9, 1.3  # storey height (an office floor to floor) and the camera's height
N = 20


def corridor(x0: float, n: int, z: float) -> Poses:
    """Keyframes 0.5 m apart along x at height z, heading +x."""
    return Poses(np.stack([x0 + 0.5 * np.arange(n), np.zeros(n)], axis=1), np.zeros(n), np.full(n, z))


def one_hot(n: int, offset: int = 0) -> np.ndarray:
    return np.eye(N + 8)[offset:offset + n].astype(np.float32)


MAP = corridor(0.0, N, CAM)               # the mapped corridor on the ground floor, x 0 … 9.5
UPSTAIRS = corridor(3.0, 4, CAM + H)       # x 3.0 … 4.5, one storey up, right above map keyframes 6 … 9
DESC_MAP, DESC_UP = one_hot(N), one_hot(4, 6)  # upstairs looks exactly like the floor below


def test_the_same_x_y_on_the_other_floor_is_no_ground_truth_and_novel():
    sim = DESC_UP.astype(float) @ DESC_MAP.astype(float).T
    assert ground_truth(UPSTAIRS, MAP) == ((), (), (), ())
    assert np.allclose(nearest_mapping_distance(UPSTAIRS, MAP), H)
    v = judge_window(sim, UPSTAIRS, MAP, N, P)
    assert v.kind == NOVEL and v.type == "A.O." and v.measure.s_minus == 1.0  # the look of a mapped place
    flat = judge_window(sim, replace(UPSTAIRS, z=None), replace(MAP, z=None), N, P,
                        route=np.abs(np.subtract.outer(np.arange(N), np.arange(N))) * 0.5)
    assert flat.kind == REVISIT  # what the plane alone said


def test_mining_agrees_windows_upstairs_are_novel_and_a_derived_window_keeps_the_floor_above():
    mapt = Track("map", np.arange(N), MAP, 0.5 * np.arange(N), DESC_MAP)
    test = Track("test", np.arange(4), UPSTAIRS, 20.0 + 0.5 * np.arange(4), DESC_UP)
    both = Poses.concat(MAP, UPSTAIRS)
    route = travel_route(np.r_[mapt.s, test.s], both.xy, np.r_[np.zeros(N), np.ones(4)], both.z)
    cands = measure_windows(mapt, test, route, P, WindowPlan(stride=1, variants=("kidnapped",)))
    assert cands and all(c.verdict.kind == NOVEL and c.type == "A.O." for c in cands)
    # A map that rode the lift: the ground floor, then the same corridor upstairs. A revisit downstairs,
    # made novel by deleting the map within the halo: the floor above, 3.9 m up, stays in the map.
    two = Poses.concat(MAP, corridor(0.0, N, CAM + H))
    mapt2 = Track("map", np.arange(2 * N), two, 0.5 * np.arange(2 * N), np.concatenate([DESC_MAP, DESC_MAP]))
    down = Track("test", np.arange(4), corridor(3.0, 4, CAM), 40.0 + 0.5 * np.arange(4), DESC_UP)
    pts = Poses.concat(two, down.poses)
    route2 = travel_route(np.r_[mapt2.s, down.s], pts.xy, np.r_[np.zeros(2 * N), np.ones(4)], pts.z)
    revisit = next(c for c in measure_windows(mapt2, down, route2, P, WindowPlan(stride=1, variants=("kidnapped",)))
                   if c.verdict.kind == REVISIT)
    derived = derive_novel(revisit, mapt2, down, P)
    kept = set(derived.map_keys)
    assert {N + 6, N + 7, N + 8, N + 9} <= kept  # upstairs, above the test: another place, kept
    assert not {6, 7, 8, 9} & kept and derived.type == "A.O."


def test_verify_holds_the_upstairs_window_novel_and_roles_apart_by_their_floor():
    sim = DESC_UP.astype(np.float64) @ DESC_MAP.astype(np.float64).T
    v = judge_window(sim, UPSTAIRS, MAP, N, P)
    m = v.measure
    case = Case(id="up", env="e", type="A.O.", variant="kidnapped", role="test", map=SeqRef("map", tuple(range(N))),
                intermediate=SeqRef("test", ()), test=SeqRef("test", (0, 1, 2, 3)), gt=v.gt, route_to_gt=(),
                s_plus=m.s_plus, s_minus=m.s_minus, ratio=m.ratio, distractor=m.distractor)
    params = SplitParams(name="t", model="m", seed=0, measure=P)
    poses, desc = {"map": MAP, "test": UPSTAIRS}, {"map": DESC_MAP, "test": DESC_UP}
    assert check_case(case, poses, desc, params) == []
    flat = {k: replace(p, z=None) for k, p in poses.items()}
    assert check_case(case, flat, desc, params)[0].startswith("up: stored A.O., but the window is revisit")
    # A validation case downstairs and a test case right above it: 3.9 m apart, not the same place.
    down = replace(case, id="down", role="val", test=SeqRef("down", (0, 1, 2, 3)))
    both = {**poses, "down": corridor(3.0, 4, CAM)}
    assert check_roles([case, down], both, P.halo) == []
    assert check_roles([case, down], {k: replace(p, z=None) for k, p in both.items()}, P.halo)


def test_block_roles_keep_a_gap_by_3d_distance():
    # Two test tracks of one environment, the same x, y on two floors: a validation block upstairs
    # leaves the floor below test keyframes, not a gap.
    up, down = UPSTAIRS.points, corridor(3.0, 4, CAM).points
    windows = [RoleWindow(0, (0, 1, 2, 3), "A.O."), RoleWindow(1, (0, 1, 2, 3), "A.O.")]
    roles = block_roles([up, down], windows, 0.5, 0, 4, P.halo, min_cases=1).roles
    assert sorted(int(r[0]) for r in roles) == [0, 1] and all(len(set(r.tolist())) == 1 for r in roles)
