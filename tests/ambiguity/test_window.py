"""The window kernel (DESIGN §3) on hand-built corridors: revisit, novel or neither, from poses and
similarities alone. Each test names the old behaviour it rules out."""

import numpy as np
import pytest

from topobench_sim.ambiguity.window import (BELOW_TAU_A, NEITHER, NOVEL, PARTIAL, REVISIT, UNRECOGNISABLE, Poses,
                                            ground_truth, judge_window)
from topobench_sim.records import MeasureParams

P = MeasureParams()  # L 10, L_a 2, α 0.9, τ_a 0.35, T2 0.35, halo 3 m, ground truth 1.5 m / 90°


def line(x0: float, n: int, y: float = 0.0, step: float = 0.5, yaw: float = 0.0) -> Poses:
    return Poses(np.stack([x0 + step * np.arange(n), np.full(n, y)], axis=1), np.full(n, yaw))


def route_of(prior: Poses) -> np.ndarray:
    return np.linalg.norm(prior.xy[:, None] - prior.xy[None], axis=2)


MAP = line(0.0, 40)  # a mapped corridor from x = 0 to 19.5 m, keyframes 0.5 m apart


def test_ground_truth_is_position_and_heading_only():
    test = Poses(np.array([[0.0, 0.0]]), np.array([0.0]))
    prior = Poses(np.array([[1.0, 0.0], [0.5, 0.0], [0.0, 2.0], [0.2, 0.0]]), np.array([0.3, np.pi, 0.0, 1.5]))
    assert ground_truth(test, prior) == ((0, 3),)


def test_a_revisit_recognised_is_typed_by_its_ratio():
    test = line(5.0, 10)                               # walks x 5.0 … 9.5: the last keyframe is map keyframe 19
    sim = np.full((10, 40), 0.1)
    sim[np.arange(10), 10 + np.arange(10)] = 0.8       # the true places
    v = judge_window(sim, test, MAP, 40, P, route=route_of(MAP))
    assert v.kind == REVISIT and v.type == "P.O." and 19 in v.gt[-1]
    assert v.measure.s_plus == pytest.approx(0.8) and v.measure.ratio == pytest.approx(0.1 / 0.8)


def test_ground_truth_never_comes_from_similarity():
    # The last keyframe revisits map keyframe 19 under a strong change of appearance (sim 0.2 < T2):
    # the old rule (ground truth needs sim ≥ T2) made it "novel" and an A.O. case whose distractor
    # could be the true place itself. Poses say revisit; unrecognisable, so the window is no case.
    test = line(5.0, 10)
    sim = np.full((10, 40), 0.1)
    sim[np.arange(10), 10 + np.arange(10)] = 0.2
    sim[-1, 30], sim[-2, 29] = 0.6, 0.6
    v = judge_window(sim, test, MAP, 40, P, route=route_of(MAP))
    assert v.kind == NEITHER and v.reason == UNRECOGNISABLE and v.type is None
    assert 19 in v.gt[-1]


def test_novel_needs_every_test_keyframe_away_from_the_map():
    # The window starts on the mapped corridor and leaves it: its first keyframes revisit the map, only
    # the last ones are new. The old rule looked at the last keyframe alone and called it A.O. — a
    # mapper that localised early and held its match was scored a failure. Now it is no case.
    test = Poses(np.stack([np.full(10, 19.5), 0.5 + 0.6 * np.arange(10)], axis=1), np.full(10, np.pi / 2))
    sim = np.full((10, 40), 0.5)
    v = judge_window(sim, test, MAP, 40, P, route=route_of(MAP))
    assert not v.gt[-1] and v.kind == NEITHER and v.reason == PARTIAL
    # The same walk 5 m off the corridor throughout is novel, and aliased (S⁻ = 0.5 ≥ τ_a): A.O.
    far = Poses(test.xy + [0.0, 3.1], test.yaw)
    v = judge_window(sim, far, MAP, 40, P)
    assert v.kind == NOVEL and v.type == "A.O." and v.measure.s_minus == pytest.approx(0.5)


def test_the_intermediate_stretch_does_not_count_against_novelty():
    # Loop variant: the robot's own intermediate keyframes lead into the test and even show its first
    # places; novelty looks at the mapping keyframes only, and the distractor is a mapping keyframe.
    test = line(30.0, 10)
    inter = line(26.0, 8)
    prior = Poses.concat(MAP, inter)
    sim = np.full((10, 48), 0.2)
    sim[:, 40:] = 0.95
    sim[-1, 12], sim[-2, 11] = 0.5, 0.5
    v = judge_window(sim, test, prior, 40, P)
    assert v.kind == NOVEL and v.type == "A.O." and v.measure.distractor == 12
    assert v.gt[0]  # its first keyframe shows an intermediate place: ground truth, yet novel to the map


def test_a_novel_window_not_aliased_is_counted_not_kept():
    v = judge_window(np.full((10, 40), 0.1), line(0.0, 10, y=10.0), MAP, 40, P)
    assert v.kind == NOVEL and v.type is None and v.reason == BELOW_TAU_A


def test_partly_overlapping_window_is_neither():
    # Last keyframe 2.5 m beside the corridor: no ground truth, but within the halo of the map.
    v = judge_window(np.full((10, 40), 0.5), line(2.0, 10, y=2.5), MAP, 40, P)
    assert v.kind == NEITHER and v.reason == PARTIAL


def test_shape_is_checked():
    with pytest.raises(ValueError, match="shape"):
        judge_window(np.zeros((3, 40)), line(0.0, 10), MAP, 40, P)
