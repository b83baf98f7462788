"""Fragile windows: which decisions of the kernel lie within the drift tolerance of their threshold,
on hand-built verdicts (T2, α, τ_a and band edges), and none for decisions made from poses alone."""

from topobench_sim.ambiguity.classify import CaseMeasure
from topobench_sim.ambiguity.drift import TOLERANCE, fragile_thresholds
from topobench_sim.ambiguity.window import BELOW_TAU_A, NEITHER, NOVEL, PARTIAL, REVISIT, UNRECOGNISABLE, Verdict
from topobench_sim.records import MeasureParams

P = MeasureParams()  # α 0.9, τ_a 0.35, T2 0.35
GT = ((), (3,))


def revisit(ratio: float, recognition: float = 0.8) -> Verdict:
    m = CaseMeasure("A+P" if ratio >= P.alpha else "P.O.", 0.8, round(0.8 * ratio, 9), ratio, 7)
    return Verdict(REVISIT, GT, (0.0,) * 10, m, None, recognition)


def novel(s_minus: float) -> Verdict:
    m = CaseMeasure("A.O." if s_minus >= P.tau_a else None, None, s_minus, None, 2)
    return Verdict(NOVEL, ((), ()), (), m, None if m.type else BELOW_TAU_A)


def test_a_ratio_within_the_tolerance_of_alpha_is_fragile_either_side():
    assert fragile_thresholds(revisit(0.9 + 0.6 * TOLERANCE.ratio), P) == ("α",)
    assert fragile_thresholds(revisit(0.9 - 0.6 * TOLERANCE.ratio), P) == ("α",)
    assert fragile_thresholds(revisit(0.9 + 2 * TOLERANCE.ratio), P) == ()


def test_recognition_near_t2_and_s_minus_near_tau_a():
    assert fragile_thresholds(revisit(0.5, recognition=0.35 + 1e-6), P) == ("T2",)
    unrecognised = Verdict(NEITHER, GT, (), None, UNRECOGNISABLE, 0.35 - 1e-6)
    assert fragile_thresholds(unrecognised, P) == ("T2",)  # could be a revisit elsewhere
    assert fragile_thresholds(novel(0.35 - 1e-6), P) == ("τ_a",)  # below τ_a here, an A.O. case elsewhere
    assert fragile_thresholds(novel(0.36), P) == ()


def test_a_band_edge_other_than_the_definition_counts_as_band():
    bands = {"A+P": (0.9, 1.2), "P.O.": (0.0, 0.9), "A.O.": (0.35, 1.0)}
    assert fragile_thresholds(revisit(1.2 - 1e-6), P, bands) == ("band",)
    assert fragile_thresholds(revisit(0.9 + 1e-6), P, bands) == ("α",)  # the band's edge is α: counted once


def test_decisions_from_poses_alone_are_never_fragile():
    partial = Verdict(NEITHER, ((), ()), (), None, PARTIAL)
    assert fragile_thresholds(partial, P) == ()
