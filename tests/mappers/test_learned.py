"""GM, SM and PBU: their defining rules and characteristic behaviour on constructed descriptors."""

import numpy as np
import pytest

from topobench_sim.mappers import BeliefUpdate, GreedyMatching, SequenceMatching, default_taus
from topobench_sim.mappers.base import hold_last

from .conftest import make_view

TAUS = np.linspace(0, 1, 101)


def _basis(n: int, dim: int = 64) -> np.ndarray:
    return np.eye(dim)[:n]


def test_hold_last_keeps_the_latest_accepted_choice():
    accept = np.array([[True, False, True, False], [False, False, False, False]])
    choice = np.array([3, 5, 7, 9])
    assert hold_last(accept, choice).tolist() == [[3, 3, 7, 7], [-1, -1, -1, -1]]


def test_gm_follows_the_rule_exactly():
    # Map: 5 orthogonal places. Test keyframes look like place 1 (0.8), then place 3 (0.6), then a tie
    # between 2 and 4 at 0.7 (ties go to the lower index).
    m = _basis(5)
    t = np.array([0.8 * m[1] + 0.6 * m[0] * 0, 0.6 * m[3], 0.7 * m[2] + 0.7 * m[4]])
    sim = np.array([[0, 1, 0, 0, 0], [0, 0, 0, 1, 0], [0, 0, 0.7071, 0, 0.7071]])
    view = make_view(m, t)
    np.testing.assert_allclose(view.test_sim, sim, atol=1e-3)
    out = GreedyMatching().run(view, np.array([0.5, 0.7071, 0.75, 1.0]))
    # τ=0.5: all accepted, last is the tie → 2. τ=0.7071: the tie's 0.70710678 > 0.7071 → 2.
    # τ=0.75: only the first two (1.0) are above → 3. τ=1.0: nothing strictly above → −1.
    assert out.pred.tolist() == [2, 2, 3, -1]
    assert out.per_frame[2].tolist() == [1, 3, 3]


def test_one_pass_sweep_equals_a_per_tau_rerun_for_the_learned_mappers():
    rng = np.random.default_rng(0)
    m = rng.normal(size=(30, 16))
    t = m[[5, 6, 7, 8, 20, 21, 22, 23, 24, 25]] + 0.8 * rng.normal(size=(10, 16))
    inter = m[[1, 2, 3]] + 0.5 * rng.normal(size=(3, 16))
    for view in (make_view(m, t), make_view(m, t, inter)):
        for mapper in (GreedyMatching(), SequenceMatching("median", name="sm-med"),
                       SequenceMatching("all", name="sm-all"), BeliefUpdate()):
            taus = default_taus(mapper)
            full = mapper.run(view, taus)
            single = np.array([mapper.run(view, np.array([tau])).pred[0] for tau in taus])
            assert full.pred.tolist() == single.tolist(), mapper.name


def test_sm_rejects_a_single_frame_spike_that_gm_accepts():
    # Ten test keyframes unlike the map, except the last, which matches map keyframe 40 strongly.
    rng = np.random.default_rng(1)
    m = rng.normal(size=(60, 32))
    t = rng.normal(size=(10, 32))
    t[-1] = m[40]
    view = make_view(m, t)
    tau = np.array([0.6])
    assert GreedyMatching().run(view, tau).pred[0] == 40
    assert SequenceMatching("median", name="sm-med").run(view, tau).pred[0] == -1
    assert SequenceMatching("all", name="sm-all").run(view, tau).pred[0] == -1
    # A whole matching sequence is accepted by both SM rules.
    t2 = m[31:41] + 0.05 * rng.normal(size=(10, 32))
    view2 = make_view(m, t2)
    assert SequenceMatching("median", name="sm-med").run(view2, tau).pred[0] == 40
    assert SequenceMatching("all", name="sm-all").run(view2, tau).pred[0] == 40


def test_pbu_ignores_a_far_jump_that_gm_takes():
    # The robot drives along the map (keyframes 10…18) and then sees a look-alike of far keyframe 50,
    # slightly better than the true next place 19.
    rng = np.random.default_rng(2)
    m = np.linalg.qr(rng.normal(size=(64, 64)))[0][:60]  # orthonormal places
    t = m[10:20] + 0.1 * rng.normal(size=(10, 64)) / 8
    t[-1] = 0.6 * m[19] + 0.8 * m[50]
    view = make_view(m, t)
    tau = np.array([0.2])
    assert GreedyMatching().run(view, tau).pred[0] == 50
    assert BeliefUpdate().run(view, tau).pred[0] in (18, 19)


def test_pbu_belief_carries_over_from_the_intermediate_stretch():
    rng = np.random.default_rng(3)
    m = np.linalg.qr(rng.normal(size=(64, 64)))[0][:40]
    inter = m[20:25] + 0.1 * rng.normal(size=(5, 64)) / 8
    t = np.concatenate([m[25:34] + 0.1 * rng.normal(size=(9, 64)) / 8, (0.6 * m[34] + 0.8 * m[5])[None]])
    view = make_view(m, t, inter)
    assert GreedyMatching().run(view, np.array([0.2])).pred[0] == 5
    assert BeliefUpdate().run(view, np.array([0.2])).pred[0] in (33, 34)


@pytest.mark.parametrize("mapper", [GreedyMatching(), BeliefUpdate(), SequenceMatching("median", name="sm-med")])
def test_novel_place_is_rejected_at_a_high_threshold(mapper):
    rng = np.random.default_rng(4)
    view = make_view(rng.normal(size=(30, 64)), rng.normal(size=(10, 64)))
    assert mapper.run(view, np.array([0.9])).pred[0] == -1
