"""The DESIGN §3 re-check of one stored case (`check.check_case`) on a hand-built corridor: a
distractor that another host's last bits chose among windows tied at S⁻ is no violation; a
distractor whose window scores less is one. Every stored difficulty factor is re-derived, and a
tampered one named."""

from dataclasses import replace

import numpy as np

from topobench_sim.ambiguity.window import Poses
from topobench_sim.check import check_case
from topobench_sim.records import Case, MeasureParams, SeqRef, SplitParams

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


def test_verify_re_derives_every_factor_and_names_a_tampered_one(example_split, tmp_path):
    import json
    import shutil

    from topobench_sim.check import check_split

    split = tmp_path / "split"
    shutil.copytree(example_split, split)
    assert check_split(split) == []
    cases = [json.loads(x) for x in (split / "cases.jsonl").read_text().splitlines()]
    by_id = {c["id"]: c for c in cases}
    by_id["revisit-17-loop"]["factors"]["aliased_extent"] = 3            # re-derived 7
    by_id["side-24-loop"]["factors"]["aliased_extent"] = 5               # an A.O. case: re-derived 6
    by_id["revisit-14-loop"]["factors"]["viewpoint_gap"]["yaw_deg"] = 12.5
    by_id["revisit-23-loop"]["factors"]["spacing_ratio"] = 1.2
    by_id["revisit-26-loop"]["factors"]["condition_pair"] = ["day", "night"]
    by_id["side-27-loop"]["factors"]["viewpoint_gap"] = {"lateral_m": 0.1, "yaw_deg": 0.0}  # novel: none
    (split / "cases.jsonl").write_text("".join(json.dumps(c) + "\n" for c in cases))
    assert check_split(split) == [
        "revisit-14-loop: stored viewpoint_gap.yaw_deg 12.5, re-derived 0.0",
        "revisit-17-loop: stored aliased_extent 3, re-derived 7",
        "revisit-23-loop: stored spacing_ratio 1.2, re-derived 1.0",
        "revisit-26-loop: stored condition_pair ['day', 'night'], meta.json gives ['day', 'dusk']",
        "side-24-loop: stored aliased_extent 5, re-derived 6",
        "side-27-loop: stored viewpoint_gap {'lateral_m': 0.1, 'yaw_deg': 0.0}, re-derived None",
    ]


def test_an_aliased_extent_that_last_bits_could_turn_is_no_violation():
    # Two test keyframes (L = 2 = L_a: one window) whose r = 0.72 + 2.4e-6 over 0.8 = 0.900003 lies within
    # the tolerance (1e-5) of α: the case is A+P with extent 1 here; another host could make it P.O. with
    # extent 0, so a stored 0 is no violation — a stored 2 (no such window) is one.
    from topobench_sim.ambiguity.factors import FactorSources, case_factors
    from topobench_sim.ambiguity.rederive import case_similarity

    n = 10
    t = np.zeros((2, n + 2))
    t[0, [1, 6, n]] = (0.8, 0.72 + 2.4e-6, 0.3)
    t[1, [2, 7, n + 1]] = (0.8, 0.72 + 2.4e-6, 0.3)
    desc = {"map": np.eye(n + 2, dtype=np.float32)[:n],
            "test": (t / np.linalg.norm(t, axis=1, keepdims=True)).astype(np.float32)}
    xs = np.arange(n, dtype=float)
    poses = {"map": Poses(np.stack([xs, np.zeros(n)], axis=1), np.zeros(n)),
             "test": Poses(np.array([[1.0, 0.0], [2.0, 0.0]]), np.zeros(2))}
    src = FactorSources(poses, {"map": xs, "test": np.array([0.0, 1.0])}, desc, {"map": "day", "test": "night"})
    route = lambda prior, members: np.min(np.abs(prior.xy[:, :1] - prior.xy[list(members), 0][None, :]), axis=1)  # noqa: E731
    params = SplitParams(name="t", model="m", seed=0, measure=MeasureParams(L=2))
    case = Case(id="c", env="e", type="A+P", variant="kidnapped", role="test", map=SeqRef("map", tuple(range(n))),
                intermediate=SeqRef("test", ()), test=SeqRef("test", (0, 1)), gt=((0, 1, 2), (1, 2, 3)),
                route_to_gt=tuple(float(x) for x in route(poses["map"], (1, 2, 3))), s_plus=None, s_minus=None,
                ratio=None, distractor=7)
    seq = case_similarity(case, desc)
    s_plus, s_minus = round((seq[1, 2] + seq[0, 1]) / 2, 9), round((seq[1, 7] + seq[0, 6]) / 2, 9)
    case = replace(case, s_plus=s_plus, s_minus=s_minus, ratio=round(s_minus / s_plus, 9))
    assert abs(case.ratio - 0.9) < 1e-5 and case.ratio >= 0.9
    factors = case_factors(case, src, params.measure, route)
    assert factors.aliased_extent == 1 and factors.condition_pair == ("day", "night")
    case = replace(case, factors=factors)
    assert check_case(case, poses, desc, params, route, src) == []
    tied = replace(case, factors=replace(factors, aliased_extent=0))
    assert check_case(tied, poses, desc, params, route, src) == []
    assert check_case(replace(case, factors=replace(factors, aliased_extent=2)), poses, desc, params, route, src) == [
        "c: stored aliased_extent 2, re-derived 1"]
