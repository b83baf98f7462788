"""The measure of a window on hand-built matrices: sequence similarity over full windows only, S⁺,
S⁻ outside the halo, the ratio and the type, one test per branch."""

import numpy as np
import pytest

from topobench_sim.ambiguity import sequence_similarity
from topobench_sim.ambiguity.classify import measure_novel, measure_revisit


def _line_route(n: int, spacing: float = 1.0) -> np.ndarray:
    x = np.arange(n) * spacing
    return np.abs(x[:, None] - x[None, :])


def _r2g(route: np.ndarray, members) -> np.ndarray:
    return np.min(route[:, list(members)], axis=1)


def revisit(sim, members, route, n_mapping=None, alpha=0.9, la=2, halo=3.0):
    n_mapping = sim.shape[1] if n_mapping is None else n_mapping
    return measure_revisit(np.asarray(sim), members, _r2g(route, members), n_mapping, alpha=alpha, la=la, halo=halo)


def test_sequence_similarity_averages_the_last_la_pairs_diagonally():
    sim = np.array([[0.0, 0.0, 0.0, 0.0],
                    [0.1, 0.2, 0.3, 0.4],
                    [0.5, 0.6, 0.7, 0.8]])
    # Sim_j = (sim[2, j] + sim[1, j-1]) / 2 for j ≥ 1; at j = 0 the window is not full (DESIGN §3).
    got = sequence_similarity(sim, 2)
    assert np.isnan(got[0])
    assert got[1:] == pytest.approx([(0.6 + 0.1) / 2, (0.7 + 0.2) / 2, (0.8 + 0.3) / 2])


def test_a_window_may_not_straddle_the_map_and_the_intermediate_stretch():
    # Columns 0–2 are mapping keyframes, 3–5 intermediate ones: j = 3 would pair t_L with the first
    # intermediate keyframe and t_{L−1} with the last mapping keyframe, which are not one sequence.
    sim = np.arange(12, dtype=float).reshape(2, 6) / 10
    got = sequence_similarity(sim, 2, n_mapping=3)
    assert np.isnan(got[0]) and np.isnan(got[3])
    assert got[4] == pytest.approx((sim[1, 4] + sim[0, 3]) / 2)
    # A test sequence shorter than L_a has no full window at all.
    assert np.isnan(sequence_similarity(sim[1:], 2)).all()


def test_revisit_with_a_twin_outside_the_halo_is_a_plus_p():
    # Map of 10 keyframes 1 m apart; the true place is 2, its twin is 8 (6 m away).
    sim = np.zeros((2, 10))
    sim[1, 2], sim[0, 1] = 0.9, 0.9
    sim[1, 8], sim[0, 7] = 0.85, 0.85
    m = revisit(sim, [2], _line_route(10))
    assert m.type == "A+P" and m.distractor == 8
    assert m.s_plus == pytest.approx(0.9) and m.s_minus == pytest.approx(0.85)
    assert m.ratio == pytest.approx(0.85 / 0.9)


def test_halo_excludes_neighbours_of_the_true_place():
    # Keyframe 4 scores as high as the truth but lies 2 m away (inside the 3 m halo): not a
    # distractor; the best one outside the halo is 9, at 0.3.
    sim = np.zeros((2, 10))
    sim[1, 2] = sim[0, 1] = 0.9
    sim[1, 4] = sim[0, 3] = 0.9
    sim[1, 9] = sim[0, 8] = 0.3
    m = revisit(sim, [2], _line_route(10))
    assert m.type == "P.O." and m.distractor == 9
    assert m.ratio == pytest.approx(0.3 / 0.9)
    assert revisit(sim, [2], _line_route(10), halo=1.0).type == "A+P"  # with a 1 m halo, 4 is the distractor


def test_partial_windows_at_the_map_start_never_count():
    # Map keyframe 0 alone would score 0.95 with the last test keyframe, but its window is not full:
    # it can be neither the true score nor a distractor (the old rule averaged the one pair there).
    sim = np.full((2, 8), 0.1)
    sim[1, 0] = 0.95
    sim[1, 5], sim[0, 4] = 0.6, 0.6
    m = revisit(sim, [5], _line_route(8))
    assert m.s_plus == pytest.approx(0.6) and m.distractor != 0 and m.s_minus == pytest.approx(0.1)
    assert revisit(sim, [0], _line_route(8)) is None  # the true place has no full window: not measurable


def test_multi_member_ground_truth_takes_the_best_member_and_excludes_all_halos():
    # The map passes the place twice: keyframes 1 and 18 (a 20-keyframe out-and-back line).
    pos = np.r_[np.arange(10), np.arange(9, -1, -1)].astype(float)
    route = np.abs(pos[:, None] - pos[None, :])
    sim = np.full((2, 20), 0.1)
    sim[1, 1], sim[1, 18] = 0.5, 0.8   # keyframe 18 is at position 1 too
    sim[1, 16] = 0.79                   # position 3: 2 m from the place, inside the halo of both passes
    m = revisit(sim, [1, 18], route, la=1)
    assert m.s_plus == pytest.approx(0.8)
    assert m.s_minus == pytest.approx(0.1)
    assert m.type == "P.O."


def test_novel_window_above_tau_a_is_a_o_and_its_distractor_is_a_mapping_keyframe():
    sim = np.full((2, 7), 0.1)
    sim[1, 3] = sim[0, 2] = 0.6
    sim[1, 6] = sim[0, 5] = 0.99   # the robot's own intermediate path (columns 5, 6): no distractor
    m = measure_novel(sim, 5, tau_a=0.35, la=2)
    assert m.type == "A.O." and m.s_minus == pytest.approx(0.6) and m.distractor == 3
    assert m.s_plus is None and m.ratio is None


def test_novel_window_below_tau_a_is_not_a_case():
    m = measure_novel(np.full((2, 5), 0.1), 5, tau_a=0.35, la=2)
    assert m.type is None and m.s_minus == pytest.approx(0.1)


def test_no_full_window_outside_the_halo_is_p_o_without_distractor():
    sim = np.full((1, 3), 0.5)
    m = revisit(sim, [1], _line_route(3), la=1)
    assert m.type == "P.O." and m.distractor is None and m.ratio is None


def test_non_positive_true_score_counts_as_a_plus_p():
    sim = np.array([[-0.2, 0.0, 0.0, 0.0, 0.1]])
    m = revisit(sim, [0], _line_route(5), la=1)
    assert m.type == "A+P" and m.ratio is None and m.distractor == 4


def test_alpha_boundary_is_inclusive():
    sim = np.zeros((1, 10))
    sim[0, 0], sim[0, 9] = 1.0, 0.9
    assert revisit(sim, [0], _line_route(10), la=1, alpha=0.9).type == "A+P"


def test_scores_are_compared_with_thresholds_at_the_precision_they_are_stored():
    # S⁺ and S⁻ are rounded to 9 decimals, r is the rounded ratio of the rounded scores, and the type is
    # decided on these stored values: a ratio 4e-11 under α in float64 is stored 0.9 and typed A+P, so
    # cases.jsonl's own numbers give its type back exactly.
    sim = np.zeros((2, 10))
    sim[1, 2], sim[0, 1] = 0.5, 0.5
    sim[1, 8], sim[0, 7] = 0.45 - 4e-11, 0.45 - 4e-11  # r = 0.9 − 8e-11 unrounded
    m = revisit(sim, [2], _line_route(10))
    assert (m.s_plus, m.s_minus, m.ratio) == (0.5, 0.45, 0.9) and m.type == "A+P"
    assert m.ratio == round(m.s_minus / m.s_plus, 9)
    # The same rule for τ_a: an S⁻ a hair below 0.35 is stored as 0.35 and makes an A.O. case.
    novel = np.zeros((2, 6))
    novel[1, 3], novel[0, 2] = 0.35 - 3e-10, 0.35 - 3e-10
    m = measure_novel(novel, 6, tau_a=0.35, la=2)
    assert m.s_minus == 0.35 and m.type == "A.O."


def test_near_ties_of_the_distractor_go_to_the_lowest_index():
    # Two windows outside the halo whose scores differ by 1e-12 (summation order on another host) are one
    # score at the stored precision: the lower index wins on every host.
    sim = np.zeros((2, 12))
    sim[1, 2], sim[0, 1] = 0.8, 0.8
    sim[1, 7], sim[0, 6] = 0.4, 0.4
    sim[1, 10], sim[0, 9] = 0.4 + 1e-12, 0.4 + 1e-12
    assert revisit(sim, [2], _line_route(12)).distractor == 7
