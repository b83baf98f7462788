"""Operating points: the tolerance rule, its fallback and tie-breaking (DESIGN §3)."""

import numpy as np
import pytest

from topobench_sim.scoring import choose_ao_index, choose_bla_max_index


def test_prefers_at_or_above_rho_and_the_smallest_such_rate():
    # τ index:        0     1     2     3     4     5
    l_ao = np.array([0.80, 0.88, 0.89, 0.91, 0.92, 0.95])
    idx, in_tol, note = choose_ao_index(l_ao, 0.90)
    assert (idx, in_tol, note) == (3, True, None)  # 0.91 beats the closer-looking 0.89


def test_ties_go_to_the_smallest_threshold():
    l_ao = np.array([0.5, 0.91, 0.91, 0.91, 1.0])
    assert choose_ao_index(l_ao, 0.90)[0] == 1
    assert choose_bla_max_index(np.array([0.2, 0.4, 0.4, 0.1]))[0] == 1


def test_within_tolerance_below_rho_takes_the_nearest():
    l_ao = np.array([0.5, 0.875, 0.885, 0.95])
    idx, in_tol, _ = choose_ao_index(l_ao, 0.90)
    assert (idx, in_tol) == (2, True)


def test_rates_at_the_tolerance_edge_count_despite_float_rounding():
    # 87/100 is exactly 0.03 below 0.90, which binary floats put a hair outside.
    assert abs(87 / 100 - 0.90) > 0.03
    idx, in_tol, _ = choose_ao_index(np.array([0.5, 87 / 100, 1.0]), 0.90)
    assert (idx, in_tol) == (1, True)


def test_fallback_outside_tolerance_takes_smallest_tau_reaching_rho_and_flags_it():
    l_ao = np.array([0.2, 0.5, 0.97, 1.0, 0.98])
    idx, in_tol, note = choose_ao_index(l_ao, 0.90)
    assert (idx, in_tol) == (2, False)
    assert "smallest τ" in note


def test_fallback_when_rho_is_never_reached_takes_the_highest_rate():
    l_ao = np.array([0.1, 0.6, 0.7, 0.7])
    idx, in_tol, note = choose_ao_index(l_ao, 0.99)
    assert (idx, in_tol) == (2, False)
    assert "0.700" in note


def test_no_ao_validation_cases_leaves_the_point_undefined():
    idx, in_tol, note = choose_ao_index(np.full(4, np.nan), 0.9)
    assert idx is None and "A.O." in note


def test_bla_max_undefined_when_validation_bla_is():
    idx, note = choose_bla_max_index(np.full(3, np.nan))
    assert idx is None and "undefined" in note


def test_bla_max_ignores_undefined_thresholds():
    assert choose_bla_max_index(np.array([np.nan, 0.3, 0.2]))[0] == 1


@pytest.mark.parametrize("rho", [0.9, 0.99])
def test_chosen_point_within_tolerance_is_never_worse_than_another_in_tolerance(rho):
    rng = np.random.default_rng(0)
    for _ in range(200):
        l_ao = np.sort(rng.integers(0, 101, size=12)) / 100
        idx, in_tol, _ = choose_ao_index(l_ao, rho)
        if in_tol:
            inside = np.abs(l_ao - rho) <= 0.03 + 1e-9
            above = inside & (l_ao >= rho)
            pool = above if above.any() else inside
            assert pool[idx]
            assert abs(l_ao[idx] - rho) <= np.abs(l_ao[pool] - rho).min() + 1e-12


def test_worked_example_of_docs_protocol():
    taus = np.array([0.40, 0.55, 0.60, 0.65, 0.70, 0.75])
    l_ao = np.array([0.50, 0.86, 0.88, 0.93, 1.00, 1.00])
    assert taus[choose_ao_index(l_ao, 0.90)[0]] == 0.65
    assert taus[choose_ao_index(l_ao, 0.99)[0]] == 0.70
