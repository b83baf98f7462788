"""Success of a prediction: ground-truth sets, route distance, correct rejection."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from topobench_sim.records import Case, SeqRef
from topobench_sim.scoring import prediction_success, route_to_gt, success_matrix


def _case(cid: str, ctype: str, r2g: list[float], n_map: int) -> Case:
    gt_last = (0,) if r2g else ()
    return Case(id=cid, env="e", type=ctype, variant="kidnapped", role="test",
                map=SeqRef("m", tuple(range(n_map))), intermediate=SeqRef("t", ()), test=SeqRef("t", (0,)),
                gt=(gt_last,), route_to_gt=tuple(r2g), s_plus=None, s_minus=None, ratio=None, distractor=None)


def test_revisit_succeeds_within_d_of_the_true_place():
    r2g = [5.0, 2.9, 0.0, 3.0, 3.1]
    assert prediction_success(2, r2g, 3.0)
    assert prediction_success(1, r2g, 3.0)
    assert prediction_success(3, r2g, 3.0)  # exactly d counts
    assert not prediction_success(4, r2g, 3.0)
    assert not prediction_success(-1, r2g, 3.0)  # abstaining on a revisit is a failure


def test_novel_succeeds_only_by_abstaining():
    assert prediction_success(-1, [], 3.0)
    assert not prediction_success(0, [], 3.0)


def test_map_that_passes_the_true_place_twice_accepts_either_pass():
    # Map keyframes 0..9 go out along a corridor and 10..19 come back: keyframe 2 and 17 are
    # the same place. Route distance along the corridor (1 m spacing, turn at 9/10).
    pos = np.r_[np.arange(10), np.arange(9, -1, -1)].astype(float)
    route = np.abs(pos[:, None] - pos[None, :])
    r2g = route_to_gt(route, [2, 17])
    assert r2g[2] == 0 and r2g[17] == 0
    assert prediction_success(17, r2g, 3.0) and prediction_success(2, r2g, 3.0)
    assert not prediction_success(9, r2g, 3.0)  # 7 m from both passes


def test_route_to_gt_of_a_novel_case_is_empty():
    assert route_to_gt(np.zeros((3, 3)), []).size == 0


@settings(max_examples=60, deadline=None)
@given(st.data())
def test_success_matrix_equals_elementwise_rule(data):
    n_cases = data.draw(st.integers(1, 8))
    cases, preds = [], []
    n_taus = data.draw(st.integers(1, 6))
    for i in range(n_cases):
        n_map = data.draw(st.integers(1, 7))
        novel = data.draw(st.booleans())
        r2g = [] if novel else data.draw(st.lists(st.floats(0, 10), min_size=n_map, max_size=n_map))
        cases.append(_case(f"c{i}", "A.O." if novel else "P.O.", r2g, n_map))
        preds.append(data.draw(st.lists(st.integers(-1, n_map - 1), min_size=n_taus, max_size=n_taus)))
    pred = np.array(preds)
    got = success_matrix(pred, cases, 3.0)
    want = [[prediction_success(p, c.route_to_gt, 3.0) for p in row] for c, row in zip(cases, preds)]
    assert got.tolist() == want


def test_success_radius_per_case_for_merged_indoor_and_outdoor_splits():
    indoor, outdoor = _case("in", "P.O.", [10.0, 0.0], 2), _case("out", "P.O.", [10.0, 0.0], 2)
    got = success_matrix(np.array([[0, 1], [0, 1]]), [indoor, outdoor], np.array([3.0, 25.0]))
    assert got.tolist() == [[False, True], [True, True]]
