"""The vectorised sweep against a brute-force loop, and the summary's shape."""

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from topobench_sim.records import CASE_TYPES
from topobench_sim.scoring import Outcomes, choose_ao_index, choose_bla_max_index, summarise


def _brute_bla(ks, ns):
    if min(ns) == 0:
        return None
    prod = 1.0
    for k, n in zip(ks, ns):
        prod *= (k + 0.5) / (n + 1)
    return prod ** (1 / 3)


def _brute(types, roles, success, taus, role):
    rows = []
    for ti in range(len(taus)):
        ks, ns = [0, 0, 0], [0, 0, 0]
        for c in range(len(types)):
            if roles[c] != role:
                continue
            ns[types[c]] += 1
            ks[types[c]] += int(success[c][ti])
        rows.append((ks, ns))
    return rows


@settings(max_examples=80, deadline=None)
@given(st.data())
def test_sweep_equals_brute_force_loop(data):
    n_cases = data.draw(st.integers(1, 30))
    n_taus = data.draw(st.integers(1, 12))
    types = data.draw(st.lists(st.integers(0, 2), min_size=n_cases, max_size=n_cases))
    roles = data.draw(st.lists(st.integers(0, 1), min_size=n_cases, max_size=n_cases))
    success = data.draw(st.lists(st.lists(st.booleans(), min_size=n_taus, max_size=n_taus),
                                 min_size=n_cases, max_size=n_cases))
    taus = np.cumsum(np.ones(n_taus)) / n_taus
    out = Outcomes(tuple(f"c{i}" for i in range(n_cases)), np.array(types), np.array(roles), taus,
                   np.array(success, dtype=bool))
    summary = summarise(out)
    val, test = _brute(types, roles, success, taus, 0), _brute(types, roles, success, taus, 1)
    for row, (kv, nv), (kt, nt) in zip(summary.sweep, val, test):
        for fig, ks, ns in ((row.val, kv, nv), (row.test, kt, nt)):
            assert [fig.rates[t].k for t in CASE_TYPES] == ks
            assert [fig.rates[t].n for t in CASE_TYPES] == ns
            want = _brute_bla(ks, ns)
            assert (fig.bla is None) == (want is None)
            if want is not None:
                assert math.isclose(fig.bla, want, rel_tol=1e-12)
    # Operating points are chosen on validation figures only.
    l_ao = np.array([k[2] / n[2] if n[2] else np.nan for k, n in val])
    idx, _, _ = choose_ao_index(l_ao, 0.90)
    op = summary.operating_points["ao@0.90"]
    assert op.tau == (None if idx is None else taus[idx])
    bla_val = np.array([np.nan if _brute_bla(k, n) is None else _brute_bla(k, n) for k, n in val])
    idx, _ = choose_bla_max_index(bla_val)
    assert summary.operating_points["bla_max"].tau == (None if idx is None else taus[idx])


def test_outcomes_without_thresholds_give_one_figure_over_all_cases():
    out = Outcomes(("a", "b", "c", "d"), np.array([0, 1, 2, 2]), None, None,
                   np.array([[True], [False], [True], [False]]))
    s = summarise(out)
    assert s.headline_source == "all cases" and s.sweep == () and s.operating_points == {}
    assert [s.headline.rates[t].k for t in CASE_TYPES] == [1, 0, 1]
    assert s.headline.bla == (1.5 / 2 * 0.5 / 2 * 1.5 / 3) ** (1 / 3)


def test_operating_point_applies_the_validation_threshold_to_test_cases():
    # Two thresholds. Val: A.O. succeeds only at τ=1 → ao@0.90 picks τ=1; test figures are read there.
    types = np.array([0, 1, 2, 0, 1, 2])
    roles = np.array([0, 0, 0, 1, 1, 1])
    success = np.array([[1, 0], [1, 1], [0, 1], [1, 1], [1, 0], [0, 0]], dtype=bool)
    s = summarise(Outcomes(tuple("abcdef"), types, roles, np.array([0.5, 1.0]), success))
    op = s.operating_points["ao@0.90"]
    assert op.tau == 1.0 and op.in_tolerance is False  # 1.0 is 0.1 from 0.90: fallback, flagged
    assert [op.test.rates[t].k for t in CASE_TYPES] == [1, 0, 0]
    assert [op.val.rates[t].k for t in CASE_TYPES] == [0, 1, 1]
    # BLA_max on val: τ=0.5 gives (1.5·1.5·0.5)/8 vs τ=1 (0.5·1.5·1.5)/8: a tie → smallest τ.
    assert s.operating_points["bla_max"].tau == 0.5
    assert s.headline is s.operating_points["bla_max"].test
