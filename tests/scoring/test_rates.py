"""Rates, Jeffreys intervals and BLA on hand-worked numbers."""

import numpy as np
import pytest
from scipy.special import betaln

from topobench_sim.scoring import Rate, bla, figures, jeffreys_interval, smoothed_rate


def _beta_cdf_by_quadrature(x: float, a: float, b: float) -> float:
    # Independent of scipy.stats: integrate the Beta density on a fine grid. Substituting
    # u = t**a removes the integrable singularity at 0; above 1/2 use I_x(a, b) = 1 − I_{1−x}(b, a).
    if x > 0.5:
        return 1.0 - _beta_cdf_by_quadrature(1.0 - x, b, a)
    if a >= 1:  # no singularity on [0, x]: integrate the density directly, in log space
        t = np.linspace(0.0, x, 200_001)[1:]
        pdf = np.exp((a - 1) * np.log(t) + (b - 1) * np.log1p(-t) - betaln(a, b))
        return float(np.trapezoid(np.r_[0.0 if a > 1 else pdf[0], pdf], np.r_[0.0, t]))
    u = np.linspace(0.0, x**a, 200_001)
    integrand = (1 - u ** (1.0 / a)) ** (b - 1) / a
    return float(np.trapezoid(integrand, u) / np.exp(betaln(a, b)))


@pytest.mark.parametrize("k,n", [(1, 10), (3, 10), (9, 10), (51, 384), (2, 3)])
def test_jeffreys_interval_bounds_hold_2_5_percent_in_each_tail(k, n):
    lo, hi = jeffreys_interval(k, n)
    a, b = k + 0.5, n - k + 0.5
    assert _beta_cdf_by_quadrature(float(lo), a, b) == pytest.approx(0.025, abs=2e-4)
    assert _beta_cdf_by_quadrature(float(hi), a, b) == pytest.approx(0.975, abs=2e-4)
    assert 0 < lo < k / n < hi < 1


def test_jeffreys_interval_reaches_the_boundary_at_zero_and_all_successes():
    # Brown, Cai & DasGupta (2001): at k = 0 the lower bound is 0, at k = n the upper is 1,
    # so the interval always contains the observed rate; the other bound stays the quantile.
    lo, hi = jeffreys_interval(0, 10)
    assert lo == 0 and _beta_cdf_by_quadrature(float(hi), 0.5, 10.5) == pytest.approx(0.975, abs=2e-4)
    lo, hi = jeffreys_interval(10, 10)
    assert hi == 1 and _beta_cdf_by_quadrature(float(lo), 10.5, 0.5) == pytest.approx(0.025, abs=2e-4)
    assert jeffreys_interval(1, 1)[1] == 1


def test_no_cases_gives_no_rate_and_no_interval():
    assert Rate(0, 0).rate is None and Rate(0, 0).ci is None
    assert Rate(0, 0).to_json() == {"k": 0, "n": 0, "rate": None, "ci": None}


def test_smoothed_rate_is_jeffreys_posterior_mean():
    assert smoothed_rate(0, 0) == 0.5
    assert smoothed_rate(3, 9) == pytest.approx(3.5 / 10)


def test_bla_equal_smoothed_rates_is_that_rate():
    # (1+.5)/3 = (2+.5)/5 = (3+.5)/7 = 0.5
    assert bla(np.array([1, 2, 3]), np.array([2, 4, 6])) == pytest.approx(0.5)


def test_bla_all_zero_and_all_one():
    assert bla(np.array([0, 0, 0]), np.array([9, 9, 9])) == pytest.approx(0.05)
    assert bla(np.array([9, 9, 9]), np.array([9, 9, 9])) == pytest.approx(0.95)
    # All-zero rates never give BLA 0: smoothing keeps one bad type from hiding the others.
    assert figures([0, 0, 0], [4, 4, 4]).bla == pytest.approx(0.1)


def test_bla_mixed_is_geometric_mean():
    # 0.5/5 = 0.1, 4.5/5 = 0.9, 9.5/10 = 0.95
    assert figures([0, 4, 9], [4, 4, 9]).bla == pytest.approx(0.0855 ** (1 / 3))


def test_bla_reproduces_the_paper_pbu_row():
    # Table II, PBU at BLA_max: 0.235 / 0.646 / 0.165 of 51 / 384 / 194 cases → BLA 0.295.
    k = [round(0.235 * 51), round(0.646 * 384), round(0.165 * 194)]
    assert k == [12, 248, 32]
    assert figures(k, [51, 384, 194]).bla == pytest.approx(0.295, abs=1e-3)


def test_missing_type_makes_bla_null_with_reason():
    fig = figures([3, 0, 2], [5, 0, 4])
    assert fig.bla is None
    assert "P.O." in fig.bla_reason
    assert fig.to_json()["bla"] is None
    both = figures([3, 0, 0], [5, 0, 0])
    assert "P.O., A.O." in both.bla_reason


def test_bla_vectorised_over_thresholds_marks_undefined_rows_nan():
    values = bla(np.array([[1, 2, 3], [0, 0, 0]]), np.array([2, 4, 6]))
    assert values == pytest.approx([0.5, (0.5 / 3 * 0.5 / 5 * 0.5 / 7) ** (1 / 3)])
    assert np.isnan(bla(np.array([[1, 0, 3]]), np.array([2, 0, 6]))).all()


def test_worked_example_of_docs_protocol():
    fig = figures([1, 6, 5], [5, 8, 6])
    assert round(fig.bla, 3) == 0.522
    assert [tuple(round(x, 3) for x in fig.rates[t].ci) for t in ("A+P", "P.O.", "A.O.")] == [
        (0.023, 0.629), (0.408, 0.944), (0.442, 0.981)]
