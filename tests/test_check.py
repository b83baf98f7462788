"""The DESIGN §3 re-check of one stored case (`check.check_case`) on a hand-built corridor: a
distractor that another host's last bits chose among windows tied at S⁻ is no violation; a
distractor whose window scores less is one."""

from dataclasses import replace

import numpy as np

from topobench_sim.ambiguity.window import Poses
from topobench_sim.check import check_case
from topobench_sim.records import Case, SeqRef, SplitParams

PARAMS = SplitParams(name="t", model="m", seed=0)


def _corridor() -> tuple[Case, dict, dict]:
    # Map keyframes 1 m apart along x (one-hot descriptors); two test keyframes at x = 1, 2. The last
    # one's true place is map keyframe 2 (S⁺ = 0.8), and the windows ending at 7 and at 9, both
    # beyond the 3 m halo, tie at S⁻ = 0.4.
    n = 10
    mapping = np.eye(n + 2)[:n]
    t0, t1 = np.zeros(n + 2), np.zeros(n + 2)
    t0[[1, 6, 8]], t1[[2, 7, 9]] = (0.8, 0.4, 0.4), (0.8, 0.4, 0.4)
    t0[n], t1[n + 1] = 0.2, 0.2  # the rest of each unit vector, unlike any map keyframe
    desc = {"map": mapping.astype(np.float32),
            "test": (np.stack([t0, t1]) / np.linalg.norm(np.stack([t0, t1]), axis=1, keepdims=True)).astype(np.float32)}
    poses = {"map": Poses(np.stack([np.arange(n, dtype=float), np.zeros(n)], axis=1), np.zeros(n)),
             "test": Poses(np.array([[1.0, 0.0], [2.0, 0.0]]), np.zeros(2))}
    sim = desc["test"].astype(np.float64) @ desc["map"].astype(np.float64).T
    s_plus, s_minus = round((sim[1, 2] + sim[0, 1]) / 2, 9), round((sim[1, 7] + sim[0, 6]) / 2, 9)
    case = Case(id="c", env="e", type="P.O.", variant="kidnapped", role="test", map=SeqRef("map", tuple(range(n))),
                intermediate=SeqRef("test", ()), test=SeqRef("test", (0, 1)), gt=((0, 1, 2), (1, 2, 3)),
                route_to_gt=tuple(float(min(abs(j - g) for g in (1, 2, 3))) for j in range(n)),
                s_plus=s_plus, s_minus=s_minus, ratio=round(s_minus / s_plus, 9), distractor=7)
    return case, poses, desc


def test_the_case_as_derived_holds():
    case, poses, desc = _corridor()
    assert check_case(case, poses, desc, PARAMS) == []


def test_a_distractor_tied_at_s_minus_is_no_violation_but_one_that_scores_less_is():
    case, poses, desc = _corridor()
    assert check_case(replace(case, distractor=9), poses, desc, PARAMS) == []  # the tie went the other way
    assert check_case(replace(case, distractor=8), poses, desc, PARAMS) == [
        "c: stored distractor 8, re-derived 7"]
