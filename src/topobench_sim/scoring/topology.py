"""Topological consistency of a mapper's graph (DESIGN §3): edge precision and policy-conditioned edge recall."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import shortest_path


def hop_budget(edge_lengths: np.ndarray, d: float, eps: float = 1.0) -> int:
    """n = max(1, ⌊ε·d / μ_e⌋) with μ_e the median route length of the edges; unbounded (a large n) when μ_e = 0."""
    lengths = np.asarray(edge_lengths, dtype=float)
    if lengths.size == 0:
        return 1
    mu = float(np.median(lengths))
    if mu <= 0:
        return np.iinfo(np.int32).max
    return max(1, math.floor(eps * d / mu + 1e-9))


@dataclass(frozen=True)
class Consistency:
    """Edge precision and recall of a graph, with the quantities they were computed from."""

    precision: float | None
    recall: float | None
    hop_budget: int
    median_edge: float | None
    pairs_within_budget: int
    chance_pairs: int

    def to_json(self) -> dict:
        """All fields as a JSON object."""
        return {"precision": self.precision, "recall": self.recall, "hop_budget": self.hop_budget,
                "median_edge": self.median_edge, "pairs_within_budget": self.pairs_within_budget,
                "chance_pairs": self.chance_pairs}


def topological_consistency(route: np.ndarray, edges: np.ndarray, d: float, eps: float = 1.0) -> Consistency:
    """Score a graph whose nodes are numbered in the order the mapper created them.

    `route` is the N×N route distance between the nodes' places and `edges` an (E, 2) array
    of node pairs. Precision: of the node pairs within the hop budget, the share within d.
    Recall: of the pairs the mapper had the chance to connect (consecutive nodes, and a
    node created within d of an earlier node), the share within the hop budget.
    """
    route = np.asarray(route, dtype=float)
    n_nodes = route.shape[0]
    edges = np.asarray(edges, dtype=np.int64).reshape(-1, 2)
    lengths = route[edges[:, 0], edges[:, 1]] if len(edges) else np.zeros(0)
    budget = hop_budget(lengths, d, eps)
    adj = coo_matrix((np.ones(len(edges)), (edges[:, 0], edges[:, 1])), shape=(n_nodes, n_nodes)).tocsr()
    hops = shortest_path(adj, directed=False, unweighted=True)
    iu, ju = np.triu_indices(n_nodes, k=1)
    within = hops[iu, ju] <= budget
    n_within = int(within.sum())
    precision = float(np.mean(route[iu, ju][within] <= d)) if n_within else None
    chance = (ju == iu + 1) | (route[iu, ju] <= d)
    n_chance = int(chance.sum())
    recall = float(np.mean(within[chance])) if n_chance else None
    return Consistency(precision, recall, budget, float(np.median(lengths)) if len(lengths) else None,
                       n_within, n_chance)
