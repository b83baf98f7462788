"""Success of a prediction: ground-truth sets, route distance, correct rejection."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from topobench_sim.records import Case, SeqRef
from topobench_sim.scoring import prediction_success, route_to_gt, success_matrix


def _case(cid: str, ctype: str, r2g: list[float], n_map: int, n_inter: int = 0) -> Case:
    gt_last = (0,) if r2g else ()
    return Case(id=cid, env="e", type=ctype, variant="loop" if n_inter else "kidnapped", role="test",
                map=SeqRef("m", tuple(range(n_map))), intermediate=SeqRef("t", tuple(range(n_inter))),
                test=SeqRef("t", (n_inter,)), gt=(gt_last,), route_to_gt=tuple(r2g), s_plus=None, s_minus=None,
                ratio=None, distractor=None)


def test_revisit_succeeds_within_d_of_the_true_place():
    c = _case("r", "P.O.", [5.0, 2.9, 0.0, 3.0, 3.1], 5)
    assert prediction_success(2, c, 3.0)
    assert prediction_success(1, c, 3.0)
    assert prediction_success(3, c, 3.0)  # exactly d counts
    assert not prediction_success(4, c, 3.0)
    assert not prediction_success(-1, c, 3.0)  # abstaining on a revisit is a failure


def test_novel_succeeds_by_abstaining():
    c = _case("n", "A.O.", [], 3)
    assert prediction_success(-1, c, 3.0)
    assert not prediction_success(0, c, 3.0) and not prediction_success(2, c, 3.0)


def test_novel_loop_case_may_answer_its_own_intermediate_path():
    # Map indices 0..3 are mapping keyframes, 4..5 the robot's own intermediate keyframes: naming one
    # of those is no aliasing error (DESIGN §3); naming a mapping keyframe is.
    c = _case("n", "A.O.", [], 4, n_inter=2)
    assert prediction_success(4, c, 3.0) and prediction_success(5, c, 3.0) and prediction_success(-1, c, 3.0)
    assert not prediction_success(3, c, 3.0)
    assert success_matrix(np.array([[-1, 0, 3, 4, 5]]), [c], 3.0).tolist() == [[True, False, False, True, True]]


def test_map_that_passes_the_true_place_twice_accepts_either_pass():
    # Map keyframes 0..9 go out along a corridor and 10..19 come back: keyframe 2 and 17 are
    # the same place. Route distance along the corridor (1 m spacing, turn at 9/10).
    pos = np.r_[np.arange(10), np.arange(9, -1, -1)].astype(float)
    route = np.abs(pos[:, None] - pos[None, :])
    r2g = route_to_gt(route, [2, 17])
    assert r2g[2] == 0 and r2g[17] == 0
    c = _case("twice", "P.O.", list(r2g), 20)
    assert prediction_success(17, c, 3.0) and prediction_success(2, c, 3.0)
    assert not prediction_success(9, c, 3.0)  # 7 m from both passes


def test_route_to_gt_of_a_novel_case_is_empty():
    assert route_to_gt(np.zeros((3, 3)), []).size == 0


@settings(max_examples=60, deadline=None)
@given(st.data())
def test_success_matrix_equals_elementwise_rule(data):
    n_cases = data.draw(st.integers(1, 8))
    cases, preds = [], []
    n_taus = data.draw(st.integers(1, 6))
    for i in range(n_cases):
        n_map, n_inter = data.draw(st.integers(1, 7)), data.draw(st.integers(0, 3))
        novel = data.draw(st.booleans())
        r2g = [] if novel else data.draw(st.lists(st.floats(0, 10), min_size=n_map + n_inter, max_size=n_map + n_inter))
        cases.append(_case(f"c{i}", "A.O." if novel else "P.O.", r2g, n_map, n_inter))
        preds.append(data.draw(st.lists(st.integers(-1, n_map + n_inter - 1), min_size=n_taus, max_size=n_taus)))
    pred = np.array(preds)
    got = success_matrix(pred, cases, 3.0)
    want = [[prediction_success(p, c, 3.0) for p in row] for c, row in zip(cases, preds)]
    assert got.tolist() == want


def test_success_radius_per_case_for_merged_indoor_and_outdoor_splits():
    indoor, outdoor = _case("in", "P.O.", [10.0, 0.0], 2), _case("out", "P.O.", [10.0, 0.0], 2)
    got = success_matrix(np.array([[0, 1], [0, 1]]), [indoor, outdoor], np.array([3.0, 25.0]))
    assert got.tolist() == [[False, True], [True, True]]
