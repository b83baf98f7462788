"""Measuring ambiguity (DESIGN §3): sequence similarity, true and distractor scores, case types."""

from topobench_sim.ambiguity.classify import CaseMeasure, classify_case, sequence_similarity
from topobench_sim.ambiguity.roles import assign_roles

__all__ = ["CaseMeasure", "assign_roles", "classify_case", "sequence_similarity"]
