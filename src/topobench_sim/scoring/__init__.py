"""Scoring (DESIGN §3): success, per-type rates with Jeffreys intervals, BLA, τ sweeps,
operating points and topological consistency. Pure: numpy and scipy only, no I/O."""

from topobench_sim.scoring.operating_points import OperatingPoint, choose_ao_index, choose_bla_max_index
from topobench_sim.scoring.rates import Figures, Rate, bla, figures, jeffreys_interval, smoothed_rate
from topobench_sim.scoring.success import prediction_success, route_to_gt, success_matrix
from topobench_sim.scoring.outcomes import Outcomes, outcomes_from_predictions
from topobench_sim.scoring.summary import ScoreSummary, SweepRow, summarise, type_counts
from topobench_sim.scoring.topology import Consistency, hop_budget, topological_consistency

__all__ = [
    "Consistency", "Figures", "OperatingPoint", "Outcomes", "Rate", "ScoreSummary", "SweepRow", "bla",
    "choose_ao_index", "choose_bla_max_index", "figures", "hop_budget", "jeffreys_interval", "outcomes_from_predictions",
    "prediction_success", "route_to_gt", "smoothed_rate", "success_matrix", "summarise",
    "topological_consistency", "type_counts",
]
