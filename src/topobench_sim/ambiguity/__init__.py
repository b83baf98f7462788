"""Measuring ambiguity (DESIGN §3): the window kernel, sequence similarity, mining windows, roles."""

from topobench_sim.ambiguity.classify import CaseMeasure, sequence_similarity
from topobench_sim.ambiguity.window import Poses, Verdict, ground_truth, judge_window

__all__ = ["CaseMeasure", "Poses", "Verdict", "ground_truth", "judge_window", "sequence_similarity"]
