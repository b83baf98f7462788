"""The difficulty factors (ambiguity/factors.py): the aliased extent on hand-worked corridors, and the
vectorised window types against the window kernel run on every prefix (brute force); the viewpoint gap
and the spacing ratio by hand."""

import numpy as np
import pytest

from topobench_sim.ambiguity.factors import (aliased_extent, relative_offset, spacing_ratio, viewpoint_gap,
                                             window_sequence_similarity, window_types)
from topobench_sim.ambiguity.classify import sequence_similarity
from topobench_sim.ambiguity.window import Poses, ground_truth, judge_window
from topobench_sim.records import MeasureParams, ViewpointGap

P4 = MeasureParams(L=4, la=2)


def _line(xs, y=0.0, yaw=0.0) -> Poses:
    xs = np.asarray(xs, float)
    return Poses(np.stack([xs, np.full(len(xs), y)], axis=1), np.full(len(xs), yaw))


def _corridor(distractor: list[float], true: float = 0.8):
    """Map keyframes at x = 0…11 on a straight corridor, test keyframes t_1…t_4 at x = 1…4 (the same
    heading). sim(t_k, m_k) = `true`, sim(t_k, m_{k+6}) = distractor[k−1] (6 m ahead, beyond the halo of
    every ground-truth member), 0 elsewhere. Route distance on a straight corridor is |Δx|."""
    sim = np.zeros((4, 12))
    for k in range(1, 5):
        sim[k - 1, k] = true
        sim[k - 1, k + 6] = distractor[k - 1]
    prior = _line(range(12))
    route = np.abs(np.arange(12)[:, None] - np.arange(12)[None, :]).astype(float)
    return sim, _line(range(1, 5)), prior, route


def test_the_extent_of_a_hand_worked_revisit():
    # The window ending at t_i has S⁺_i = (0.8 + 0.8)/2 = 0.8 at j = i and S⁻_i = (d_i + d_{i−1})/2 at
    # j = i + 6: r_4 = (0.8 + 0.8)/1.6 = 1.0, r_3 = (0.8 + 0.7)/1.6 = 0.9375, r_2 = (0.7 + 0.2)/1.6 = 0.5625.
    sim, test, prior, route = _corridor([0.2, 0.7, 0.8, 0.8])
    types = window_types(sim, test, prior, 12, P4, route=route)
    assert types == (None, "P.O.", "A+P", "A+P")   # i = 1 has no full window of L_a = 2
    assert aliased_extent(types) == 2
    # Every window aliased: the extent is L − L_a + 1 = 3 at most.
    assert aliased_extent(window_types(*_corridor([0.8, 0.8, 0.8, 0.8])[:3], 12, P4, route=route)) == 3
    # The last window P.O. (r_4 = (0.5 + 0.8)/1.6 = 0.8125): extent 0, whatever the earlier windows are.
    sim, test, prior, route = _corridor([0.8, 0.8, 0.8, 0.5])
    assert aliased_extent(window_types(sim, test, prior, 12, P4, route=route)) == 0


def test_the_extent_stops_where_the_ground_truth_ends():
    # t_2 stands 2 m off the corridor: no map keyframe within 1.5 m, so the window ending there is
    # partly overlapping (no case) even though its ratio would be high; the count stops at i = 3.
    sim, test, prior, route = _corridor([0.8, 0.8, 0.8, 0.8])
    xy = np.array(test.xy)
    xy[1, 1] = 2.0
    types = window_types(sim, Poses(xy, test.yaw), prior, 12, P4, route=route)
    assert types == (None, None, "A+P", "A+P") and aliased_extent(types) == 2
    # An unrecognisable t_3 (best sim to its ground truth 0.3 < T2 = 0.35) stops it at i = 4.
    sim[2, 3] = 0.3
    types = window_types(sim, test, prior, 12, P4, route=route)
    assert types[2] is None and aliased_extent(types) == 1


def test_the_extent_of_a_hand_worked_novel_case():
    # Test keyframes 10 m off the corridor (novel from the first). S⁻_i is the best full window over the
    # mapping keyframes: sim(t_k, m_k) = s_k, so S⁻_4 = (0.5 + 0.4)/2 = 0.45, S⁻_3 = (0.4 + 0.3)/2 = 0.35,
    # S⁻_2 = (0.3 + 0.2)/2 = 0.25 < τ_a = 0.35.
    sim = np.zeros((4, 12))
    for k, s in zip(range(1, 5), (0.2, 0.3, 0.4, 0.5)):
        sim[k - 1, k] = s
    types = window_types(sim, _line(range(1, 5), y=10.0), _line(range(12)), 12, P4)  # no routes needed
    assert types == (None, None, "A.O.", "A.O.") and aliased_extent(types) == 2


def _random_window(rng: np.random.Generator):
    """A map on a corridor (with some of its keyframes turned around), intermediate keyframes, and test
    keyframes near the map, far from it, or some of each; random similarities and Euclidean routes."""
    n_map, n_inter, L = 14, int(rng.integers(0, 4)), int(rng.integers(3, 8))
    mxy = np.stack([np.arange(n_map, dtype=float), rng.normal(0, 0.3, n_map)], axis=1)
    myaw = np.where(rng.random(n_map) < 0.2, np.pi, 0.0) + rng.normal(0, 0.2, n_map)
    mode = rng.integers(3)
    x0 = rng.uniform(0, n_map - L)
    txy = np.stack([x0 + np.arange(L), rng.normal(0, 0.6, L)], axis=1)
    if mode == 1:
        txy[:, 1] += 8.0                              # novel: every keyframe beyond the halo
    elif mode == 2:
        txy[: int(rng.integers(1, L)), 1] += 8.0      # arrives from off the map
    tyaw = rng.normal(0, 0.4, L)
    ixy = txy[0] - np.stack([np.arange(n_inter, 0, -1, dtype=float), np.zeros(n_inter)], axis=1)
    prior = Poses(np.concatenate([mxy, ixy]), np.concatenate([myaw, np.zeros(n_inter)]))
    sim = rng.uniform(-0.1, 0.9, (L, n_map + n_inter))
    if rng.random() < 0.5:
        sim = np.round(sim, 1)                       # ties at stored precision
    route = np.linalg.norm(prior.xy[:, None] - prior.xy[None], axis=2)
    params = MeasureParams(L=L, la=int(rng.integers(1, 4)), alpha=float(rng.choice([0.7, 0.9])))
    return sim, Poses(txy, tyaw), prior, n_map, params, route


def test_window_types_equal_the_kernel_on_every_prefix():
    seen = set()
    for seed in range(150):
        sim, test, prior, n_map, params, route = _random_window(np.random.default_rng(seed))
        brute = tuple(judge_window(sim[:i], test.take(range(i)), prior, n_map, params, route=route).type
                      for i in range(1, len(test.yaw) + 1))
        fast = window_types(sim, test, prior, n_map, params, route=route)
        assert fast == brute, seed
        by_fn = window_types(sim, test, prior, n_map, params,
                             route_to_gt=lambda g: np.min(route[:, list(g)], axis=1))
        assert by_fn == brute, seed
        seen.update(brute)
        e = aliased_extent(fast)
        assert 0 <= e <= len(test.yaw) - params.la + 1
    assert seen >= {None, "A+P", "P.O.", "A.O."}  # every outcome of the kernel was exercised


def test_the_windows_sequence_similarity_is_the_kernels_row_by_row():
    rng = np.random.default_rng(3)
    sim = rng.uniform(-1, 1, (6, 9))
    for la in (1, 2, 3):
        seq = window_sequence_similarity(sim, la, 7)
        for e in range(6):
            want = sequence_similarity(sim[: e + 1], la, 7)
            np.testing.assert_array_equal(seq[e], want)  # bit for bit: the same sums in the same order


def test_relative_offset_and_the_viewpoint_gap_by_hand():
    # Map keyframe 0 at the origin heading +y (90°), keyframe 1 at (5, 0) heading +x. Test keyframe 0
    # at (0.5, 0.3) heading 100°: 0.583 m away, lateral = |x offset| = 0.5 m, yaw difference 10°. Test
    # keyframe 1 at (5.2, −0.4) heading 0.5 rad: lateral = |y offset| = 0.4 m, 28.65°. Test keyframe 2
    # has no ground truth, and keyframe 3's only member is an intermediate keyframe (index 2 ≥ n_mapping).
    prior = Poses(np.array([[0.0, 0.0], [5.0, 0.0], [9.0, 0.0]]), np.array([np.pi / 2, 0.0, 0.0]))
    test = Poses(np.array([[0.5, 0.3], [5.2, -0.4], [20.0, 0.0], [9.0, 0.1]]),
                 np.array([np.radians(100), 0.5, 0.0, 0.0]))
    dist, lateral = relative_offset(test, prior)
    assert dist[0, 0] == pytest.approx(np.hypot(0.5, 0.3)) and lateral[0, 0] == pytest.approx(0.5)
    assert lateral[1, 1] == pytest.approx(0.4)
    gt = ground_truth(test, prior)
    assert gt == ((0,), (1,), (), (2,))
    gap = viewpoint_gap(test, prior, gt, n_mapping=2)
    assert gap == ViewpointGap(lateral_m=0.45, yaw_deg=round((10 + np.degrees(0.5)) / 2, 6))
    assert viewpoint_gap(test, prior, ((), (), (), (2,)), n_mapping=2) is None  # no member in the map


def test_in_3d_the_gap_is_horizontal_and_its_member_on_the_test_keyframes_storey():
    # Map keyframe 0 at (0, 0), camera 1.3 m up, heading +y; keyframe 1 right above it on the next storey
    # (z = 1.3 + 3.9). The test platform's camera is 0.8 m lower (z = 0.5) at (0.5, 0.3), heading 100°:
    # 3D distance √(0.5² + 0.3² + 0.8²) to keyframe 0, lateral 0.5 m (the height is no sideways step);
    # keyframe 1 is 4.7 m away in 3D, no ground truth, though it has the same x, y.
    prior = Poses(np.array([[0.0, 0.0], [0.0, 0.0]]), np.array([np.pi / 2, np.pi / 2]), np.array([1.3, 5.2]))
    test = Poses(np.array([[0.5, 0.3]]), np.array([np.radians(100)]), np.array([0.5]))
    dist, lateral = relative_offset(test, prior)
    assert dist[0, 0] == pytest.approx(np.sqrt(0.25 + 0.09 + 0.64))
    assert dist[0, 1] == pytest.approx(np.sqrt(0.25 + 0.09 + 4.7 ** 2))
    assert lateral[0, 0] == pytest.approx(0.5) and lateral[0, 1] == pytest.approx(0.5)
    gt = ground_truth(test, prior)
    assert gt == ((0,),)
    assert viewpoint_gap(test, prior, gt, n_mapping=2) == ViewpointGap(0.5, 10.0)
    # One storey at one camera height: the same numbers as planar poses, bit for bit.
    flat = Poses(prior.xy[:1], prior.yaw[:1])
    same = relative_offset(Poses(test.xy, test.yaw, np.array([1.3])), Poses(prior.xy[:1], prior.yaw[:1], np.array([1.3])))
    assert all(np.array_equal(a, b) for a, b in zip(same, relative_offset(Poses(test.xy, test.yaw), flat)))


def test_the_nearest_member_gives_the_gap():
    # Two members of one ground-truth set: the nearer by position (0.2 m, heading 0) is the one measured,
    # not the one with the closer heading (1.0 m away, heading 30°).
    prior = Poses(np.array([[0.0, 0.2], [1.0, 0.0]]), np.array([0.0, np.radians(30)]))
    test = Poses(np.array([[0.0, 0.0]]), np.array([np.radians(30)]))
    assert viewpoint_gap(test, prior, ((0, 1),), n_mapping=2) == ViewpointGap(0.2, 30.0)


def test_spacing_ratio_by_hand():
    # Test steps 0.5, 0.5, 0.6 (median 0.5) over map steps of 1 m: 0.5.
    assert spacing_ratio(np.array([0.0, 0.5, 1.0, 1.6]), np.arange(5.0)) == 0.5
    assert spacing_ratio(np.array([0.0, 1.0, 2.5]), np.array([0.0, 0.75, 1.5])) == pytest.approx(1.25 / 0.75)
    assert spacing_ratio(np.array([3.0]), np.arange(5.0)) is None           # one test keyframe: no step
    assert spacing_ratio(np.arange(3.0), np.zeros(4)) is None               # a map that does not move


def test_a_route_function_that_reuses_its_searches_gives_the_same_numbers():
    # A 6 × 4 m room with a wall from (3, 0) to (3, 3): routes bend around its end. The reusing route
    # function (targets: every position a prior can hold) answers exactly as the direct one; a prior
    # with a position outside the targets is measured directly.
    from topobench_sim.ambiguity.rederive import oracle_route
    from topobench_sim.world import GeodesicOracle

    free = np.ones((40, 60), bool)
    free[:30, 29:31] = False
    oracle = GeodesicOracle(free)
    rng = np.random.default_rng(0)
    targets = np.stack([rng.uniform(0.2, 5.8, 30), rng.uniform(0.2, 3.8, 30)], axis=1)
    targets = targets[free[(targets[:, 1] / 0.1).astype(int), (targets[:, 0] / 0.1).astype(int)]]
    direct, reusing = oracle_route(oracle), oracle_route(oracle, targets)
    for _ in range(20):
        rows = rng.choice(len(targets), 12, replace=False)
        prior = Poses(targets[rows], np.zeros(12))
        members = tuple(int(m) for m in rng.choice(12, int(rng.integers(1, 4)), replace=False))
        np.testing.assert_array_equal(reusing(prior, members), direct(prior, members))
    outside = Poses(np.r_[targets[:3], [[1.0, 1.0], [5.0, 1.0]]], np.zeros(5))
    np.testing.assert_array_equal(reusing(outside, (3,)), direct(outside, (3,)))
    assert direct(outside, (3,))[4] > 5.6  # 4 m apart in a straight line; around the wall's end at y = 3: 2 · √8 m
