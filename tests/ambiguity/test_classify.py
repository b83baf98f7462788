"""classify_case on hand-built matrices, one test per branch, and against the example split."""

import numpy as np
import pytest

from topobench_sim.ambiguity import classify_case, sequence_similarity
from topobench_sim.io.descriptors import read_descriptors
from topobench_sim.io.split import read_split


def _line_route(n: int, spacing: float = 1.0) -> np.ndarray:
    x = np.arange(n) * spacing
    return np.abs(x[:, None] - x[None, :])


def test_sequence_similarity_averages_the_last_la_pairs_diagonally():
    sim = np.array([[0.0, 0.0, 0.0, 0.0],
                    [0.1, 0.2, 0.3, 0.4],
                    [0.5, 0.6, 0.7, 0.8]])
    # Sim_j = (sim[2, j] + sim[1, j-1]) / 2; at j = 0 only sim[2, 0] exists.
    assert sequence_similarity(sim, 2) == pytest.approx([0.5, (0.6 + 0.1) / 2, (0.7 + 0.2) / 2, (0.8 + 0.3) / 2])


def test_revisit_with_a_twin_outside_the_halo_is_a_plus_p():
    # Map of 10 keyframes 1 m apart; the true place is 2, its twin is 8 (6 m away).
    sim = np.zeros((2, 10))
    sim[1, 2], sim[0, 1] = 0.9, 0.9
    sim[1, 8], sim[0, 7] = 0.85, 0.85
    m = classify_case(sim, [[1], [2]], _line_route(10))
    assert m.type == "A+P" and m.distractor == 8
    assert m.s_plus == pytest.approx(0.9) and m.s_minus == pytest.approx(0.85)
    assert m.ratio == pytest.approx(0.85 / 0.9)


def test_halo_excludes_neighbours_of_the_true_place():
    # Keyframe 4 scores as high as the truth but lies 2 m away (inside the 3 m halo):
    # it is not a distractor; the best one outside the halo is 9, at 0.3.
    sim = np.zeros((2, 10))
    sim[1, 2] = sim[0, 1] = 0.9
    sim[1, 4] = sim[0, 3] = 0.9
    sim[1, 9] = sim[0, 8] = 0.3
    m = classify_case(sim, [[1], [2]], _line_route(10))
    assert m.type == "P.O." and m.distractor == 9
    assert m.ratio == pytest.approx(0.3 / 0.9)
    # With a 1 m halo keyframe 4 becomes the distractor and the case A+P.
    assert classify_case(sim, [[1], [2]], _line_route(10), halo=1.0).type == "A+P"


def test_multi_member_ground_truth_takes_the_best_member_and_excludes_all_halos():
    # The map passes the place twice: keyframes 1 and 12 (route: a 20-keyframe out-and-back line).
    pos = np.r_[np.arange(10), np.arange(9, -1, -1)].astype(float)
    route = np.abs(pos[:, None] - pos[None, :])
    sim = np.full((2, 20), 0.1)
    sim[1, 1], sim[1, 18] = 0.5, 0.8   # keyframe 18 is at position 1 too
    sim[1, 16] = 0.79                   # position 3: 2 m from the place, inside the halo of both passes
    m = classify_case(sim, [[], [1, 18]], route, la=1)
    assert m.s_plus == pytest.approx(0.8)
    assert m.s_minus == pytest.approx(0.1)  # 16 is excluded; everything else scores 0.1
    assert m.type == "P.O."


def test_novel_sequence_above_tau_a_is_a_o():
    sim = np.full((2, 5), 0.1)
    sim[1, 3] = sim[0, 2] = 0.6
    m = classify_case(sim, [[], []], _line_route(5))
    assert m.type == "A.O." and m.s_minus == pytest.approx(0.6) and m.distractor == 3
    assert m.s_plus is None and m.ratio is None


def test_novel_sequence_below_tau_a_is_not_a_case():
    sim = np.full((2, 5), 0.1)
    m = classify_case(sim, [[], []], _line_route(5))
    assert m.type is None and m.s_minus == pytest.approx(0.1)


def test_sequence_shorter_than_la_near_the_map_start():
    # The true place is map keyframe 0, where no previous map keyframe exists: Sim_0 uses the single pair.
    sim = np.zeros((3, 8))
    sim[2, 0] = 0.9
    sim[2, 7], sim[1, 6] = 0.3, 0.3
    m = classify_case(sim, [[], [], [0]], _line_route(8), la=2)
    assert m.s_plus == pytest.approx(0.9)
    assert m.s_minus == pytest.approx(0.3) and m.distractor == 7
    # A one-keyframe test sequence with L_a = 2 also falls back to what exists.
    one = classify_case(sim[2:], [[0]], _line_route(8), la=2)
    assert one.s_plus == pytest.approx(0.9) and one.s_minus == pytest.approx(0.3 / 1)


def test_no_map_index_outside_the_halo_is_p_o_without_distractor():
    sim = np.full((1, 3), 0.5)
    m = classify_case(sim, [[1]], _line_route(3), la=1)
    assert m.type == "P.O." and m.distractor is None and m.ratio is None


def test_non_positive_true_score_counts_as_a_plus_p():
    sim = np.array([[-0.2, 0.0, 0.0, 0.0, 0.1]])
    m = classify_case(sim, [[0]], _line_route(5), la=1)
    assert m.type == "A+P" and m.ratio is None and m.distractor == 4


def test_alpha_boundary_is_inclusive():
    sim = np.zeros((1, 10))
    sim[0, 0], sim[0, 9] = 1.0, 0.9
    assert classify_case(sim, [[0]], _line_route(10), la=1, alpha=0.9).type == "A+P"


def test_example_split_types_are_reproduced_from_its_cached_descriptors(example_split):
    split = read_split(example_split)
    desc = {}
    for case in split.cases:
        for ref in (case.map, case.intermediate, case.test):
            if ref.traversal not in desc:
                desc[ref.traversal] = read_descriptors(example_split, split.params.model, ref.traversal)[0]
    from topobench_sim.io.traversal import read_frames
    for case in split.cases:
        prior = np.concatenate([desc[case.map.traversal][list(case.map.frames)],
                                desc[case.intermediate.traversal][list(case.intermediate.frames)]])
        sim = desc[case.test.traversal][list(case.test.frames)] @ prior.T
        frames = {r.traversal: read_frames(example_split / "traversals" / r.traversal / "frames.csv")
                  for r in (case.map, case.intermediate)}
        xy = np.array([[frames[r.traversal][i].x, frames[r.traversal][i].y]
                       for r in (case.map, case.intermediate) for i in r.frames])
        route = np.linalg.norm(xy[:, None] - xy[None], axis=2)
        p = split.params
        m = classify_case(sim, case.gt, route, alpha=p.alpha, tau_a=p.tau_a, la=p.la, halo=p.halo)
        assert m.type == case.type, case.id
        assert m.s_minus == pytest.approx(case.s_minus, abs=1e-6)
        assert m.distractor == case.distractor
