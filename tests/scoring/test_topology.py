"""Topological consistency on hand-built graphs."""

import numpy as np
import pytest

from topobench_sim.scoring import hop_budget, topological_consistency


def _line(n: int) -> np.ndarray:
    x = np.arange(n, dtype=float)
    return np.abs(x[:, None] - x[None, :])


def test_hop_budget_is_d_over_median_edge():
    assert hop_budget(np.array([1.0, 1.0, 2.0]), 3.0) == 3
    assert hop_budget(np.array([2.0]), 3.0) == 1
    assert hop_budget(np.array([5.0]), 3.0) == 1  # never below one hop
    assert hop_budget(np.array([0.5]), 3.0, eps=2.0) == 12


def test_chain_at_one_metre_spacing_is_perfect():
    route = _line(6)
    edges = np.array([[i, i + 1] for i in range(5)])
    c = topological_consistency(route, edges, d=3.0)
    assert c.hop_budget == 3
    assert c.precision == 1.0 and c.recall == 1.0


def test_wrong_loop_closure_lowers_precision():
    # Chain 0-1-2-3-4-5 plus a false edge 0–5 (5 m apart). Budget stays 3 hops (median edge 1 m).
    route = _line(6)
    edges = np.array([[i, i + 1] for i in range(5)] + [[0, 5]])
    c = topological_consistency(route, edges, d=3.0)
    # With the shortcut every pair is within 3 hops: 15 pairs, of which those ≤ 3 m apart are
    # the 12 pairs with |i − j| ≤ 3; the 3 pairs (0,4), (1,5), (0,5) are not.
    assert c.pairs_within_budget == 15
    assert c.precision == pytest.approx(12 / 15)
    assert c.recall == 1.0


def test_missing_link_lowers_recall():
    # Chain broken between 2 and 3: chance pairs are those ≤ 3 m apart (12), reachable: within each half.
    route = _line(6)
    edges = np.array([[0, 1], [1, 2], [3, 4], [4, 5]])
    c = topological_consistency(route, edges, d=3.0)
    assert c.chance_pairs == 12
    assert c.recall == pytest.approx(6 / 12)
    assert c.precision == 1.0


def test_graph_without_edges_has_no_precision_and_zero_recall():
    c = topological_consistency(_line(3), np.zeros((0, 2)), d=3.0)
    assert c.precision is None and c.recall == 0.0
