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
    for view in (make_view(m, t), make_view(m, t, inter), _loop_revisit(0.5, 0.6)):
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


# ---- PBU's "new place" state ------------------------------------------------------------------------

def _reference_pbu(view, tau: float, alpha=1.0, beta=1e-6, w_u=7, kappa=15.0, eta=0.3) -> int:
    """The belief update of the reference release, with no state for an unmapped place (what PBU did
    before it had one): every node exists from the start, α within w_u nodes, β beyond."""
    n = view.n_prior
    b = np.full(n, 1.0 / n)
    loc = -1
    for row, q in enumerate(view.sim):
        c = np.r_[0.0, np.cumsum(b)]
        near = c[np.clip(np.arange(n) + w_u + 1, 0, n)] - c[np.clip(np.arange(n) - w_u, 0, n)]
        b = (alpha * near + beta * (c[-1] - near)) * np.exp(kappa * (q - q.max()))
        b /= b.sum()
        j = int(np.argmax(b))
        if row >= view.n_inter and b[j] >= eta and q[j] > tau:
            loc = j
    return loc


def _loop_revisit(shared: float, mapped: float):
    """A loop-variant case: 40 mapped places, 10 intermediate keyframes of an unmapped stretch, then 4
    more unmapped test keyframes and 6 that revisit map places 20…25. Every test keyframe also keeps
    `shared` similarity with the newest intermediate keyframe (the same lighting, the robot's own
    recent path); the revisited places score `mapped`."""
    basis = np.eye(128)
    m, inter = basis[:40], basis[40:50]
    test = []
    for t in range(10):
        place = basis[60 + t] if t < 4 else m[20 + t - 4]
        test.append(shared * inter[-1] + mapped * place + np.sqrt(1 - shared ** 2 - mapped ** 2) * basis[100 + t])
    return make_view(m, np.array(test), inter)


@pytest.mark.parametrize("shared,mapped", [(0.5, 0.6), (0.6, 0.7)])
def test_pbu_leaves_its_own_recent_path_for_the_mapped_place(shared, mapped):
    view = _loop_revisit(shared, mapped)
    n_prior = view.n_prior
    assert _reference_pbu(view, 0.0) == n_prior - 1                 # pinned to the newest intermediate node
    assert GreedyMatching().run(view, np.array([0.0])).pred[0] == 25
    out = BeliefUpdate().run(view, np.array([0.0, 0.5]))
    assert out.pred.tolist() == [25, 25]                            # the belief re-localised onto the map


def test_pbu_believes_new_place_through_an_unmapped_stretch():
    # Loop variant: the test leaves the intermediate stretch and runs through places the map does not
    # have; each looks a little like some map place (0.3), never like the same one twice.
    rng = np.random.default_rng(5)
    basis = np.linalg.qr(rng.normal(size=(128, 128)))[0]
    m, inter = basis[:40], basis[40:50]
    test = np.array([0.3 * m[(7 * t) % 40] + 0.954 * basis[60 + t] for t in range(10)])
    test[0] = 0.8 * inter[-1] + 0.6 * basis[59]                    # still beside the last intermediate keyframe
    view = make_view(m, test, inter)
    pbu = BeliefUpdate()
    beliefs = list(pbu.beliefs(view))[view.n_inter:]              # after each test keyframe
    assert view.n_map <= int(np.argmax(beliefs[0])) < view.n_prior  # first: on its own recent path
    assert beliefs[-1][-1] > 0.9                                   # last: a place the map does not have
    assert pbu.run(view, np.array([0.0])).pred[0] == -1            # at the most permissive τ: "not mapped"
    assert GreedyMatching().run(view, np.array([0.0])).pred[0] < view.n_map  # GM takes a look-alike


def test_pbu_never_believes_in_keyframes_not_yet_seen():
    # Intermediate keyframe 2 looks like keyframe 8 (the corridor ahead): a belief over every node
    # from the start would put mass there; PBU's nodes exist only from their own keyframe on.
    basis = np.eye(64)
    m, inter = basis[:20], basis[20:30].copy()
    inter[2] = 0.6 * basis[22] + 0.8 * basis[28]
    test = 0.9 * basis[[29, 29, 29]] + 0.436 * basis[[40, 41, 42]]
    view = make_view(m, test, inter)
    pbu = BeliefUpdate()
    for row, b in enumerate(pbu.beliefs(view)):
        n_exist = view.n_map + min(row + 1, view.n_inter)
        assert len(b) == n_exist + 1 and np.isclose(b.sum(), 1.0)
        if row < view.n_inter:
            assert int(np.argmax(b)) == view.n_map + row                  # the robot is at its newest keyframe
    assert pbu.run(view, np.array([0.5])).pred[0] == view.n_map + 9


def test_pbu_transition_is_a_markov_chain():
    pbu = BeliefUpdate()
    for n_map, n_exist in ((30, 30), (30, 34), (5, 5)):
        for k in range(n_exist + 1):
            b = np.zeros(n_exist + 1)
            b[k] = 1.0
            out = pbu.predict(b, n_map)
            assert np.isclose(out.sum(), 1.0) and (out >= 0).all()
