"""Table II where operating points are undefined: each type's best test accuracy over the τ sweep,
with its τ (ties: the smallest) and 95% Jeffreys interval, worked out by hand (intervals: quantiles of
Beta(k + ½, n − k + ½), checked with scipy); defined operating points are left as they are."""

import numpy as np
from scipy.stats import beta

from topobench_sim.report.tables import (best_over_sweep, summary_markdown, table_ii_latex, table_ii_markdown,
                                         undefined_points)
from topobench_sim.scoring import Outcomes, summarise

TAUS = np.array([0.2, 0.5, 0.8])


def _ci(k, n):
    lo = 0.0 if k == 0 else beta.ppf(0.025, k + 0.5, n - k + 0.5)
    hi = 1.0 if k == n else beta.ppf(0.975, k + 0.5, n - k + 0.5)
    return lo, hi


def _doc(val_types, test_types, test_success):
    """A mapper document (results.json's per-mapper score object) from hand-made outcomes: validation
    cases of `val_types` succeed everywhere; test case i succeeds at the thresholds in test_success[i]."""
    types = list(val_types) + list(test_types)
    roles = [0] * len(val_types) + [1] * len(test_types)
    success = [[True] * len(TAUS) for _ in val_types] + [[tau in ok for tau in TAUS] for ok in test_success]
    out = Outcomes(tuple(f"c{i}" for i in range(len(types))), np.array(types), np.array(roles), TAUS,
                   np.array(success, dtype=bool))
    return summarise(out).to_json()


# A split like the real corridor: A+P and P.O. cases only (type indices 0 and 1), two of each validated.
# Test A+P (4 cases): 1/4 at τ 0.2, 3/4 at 0.5, 3/4 at 0.8 → best 3/4 at 0.5 (the tie goes to the smaller τ).
# Test P.O. (2 cases): 2/2 at 0.2, 1/2 at 0.5, 0/2 at 0.8 → best 2/2 at 0.2.
NO_AO = _doc([0, 0, 1, 1], [0, 0, 0, 0, 1, 1],
             [{0.2, 0.5, 0.8}, {0.5, 0.8}, {0.5, 0.8}, set(), {0.2, 0.5}, {0.2}])


def test_best_over_the_sweep_is_worked_out_by_hand():
    assert undefined_points(NO_AO) == ["ao@0.90", "ao@0.99", "bla_max"]
    best = best_over_sweep(NO_AO)
    ap, po = best["A+P"], best["P.O."]
    assert (ap["k"], ap["n"], ap["tau"]) == (3, 4, 0.5) and ap["rate"] == 0.75
    assert (po["k"], po["n"], po["tau"]) == (2, 2, 0.2) and po["rate"] == 1.0
    assert np.allclose(ap["ci"], _ci(3, 4)) and np.allclose(po["ci"], _ci(2, 2))
    assert best["A.O."] is None  # no A.O. test case: nothing to maximise


def test_table_ii_shows_the_best_over_the_sweep_where_no_point_is_defined():
    table = table_ii_markdown({"gm": NO_AO})
    lo, hi = _ci(3, 4)
    lo2, _ = _ci(2, 2)
    row = f"| gm | 0.750 [{lo:.3f}, {hi:.3f}] @ 0.5 | 1.000 [{lo2:.3f}, 1.000] @ 0.2 | — |"
    assert row == "| gm | 0.750 [0.284, 0.972] @ 0.5 | 1.000 [0.333, 1.000] @ 0.2 | — |"
    assert row in table.splitlines()
    assert "### Best over the τ sweep (no operating point: no A.O. validation cases)" in table
    assert "not an operating point; no BLA" in table  # BLA stays undefined, nothing is invented
    assert "| gm |" + " — |" * 15 in table  # the operating points themselves stay undefined
    # The footnote gives the first undefined point's reason (L_A.O.@90's), whatever the hash seed.
    assert NO_AO["operating_points"]["ao@0.90"]["note"] != NO_AO["operating_points"]["bla_max"]["note"]
    assert f"Undefined operating points (—): {NO_AO['operating_points']['ao@0.90']['note']}." in table
    tex = table_ii_latex({"gm_x": NO_AO})
    assert r"Best over the $\tau$ sweep (no operating point: no A.O. validation cases)" in tex
    assert (r"gm\_x & \makecell{0.750\\ \scriptsize[0.28, 0.97]\\ \scriptsize$\tau = 0.5$} & "
            r"\makecell{1.000\\ \scriptsize[0.33, 1.00]\\ \scriptsize$\tau = 0.2$} & -- \\") in tex
    # What `topobench score` prints for such a file says the same.
    from topobench_sim.scoring.summary import ScoreSummary

    text = summary_markdown(ScoreSummary.from_json(NO_AO), sweep=False)
    assert "## Best over the τ sweep (no operating point" in text
    assert "| this file | 0.750 [0.284, 0.972] @ 0.5 |" in text


def test_defined_points_are_kept_and_only_undefined_runs_get_the_block():
    # Every type validated: A.O. (index 2) validation succeeds everywhere, so every point is defined.
    full = _doc([0, 1, 2], [0, 1, 2], [{0.2}, {0.5}, {0.8}])
    alone = table_ii_markdown({"gm@run-a": full})
    assert "Best over" not in alone and "Best over" not in table_ii_latex({"gm@run-a": full})
    both = table_ii_markdown({"gm@run-a": full, "gm@run-b": NO_AO})
    row_a = next(ln for ln in alone.splitlines() if ln.startswith("| gm@run-a |"))
    assert row_a in both.splitlines()  # the defined operating points, exactly as they were
    block = both.split("### Best over")[1]
    assert "| gm@run-b | 0.750" in block and "gm@run-a" not in block
    assert table_ii_latex({"gm@run-a": full, "gm@run-b": NO_AO}).count(r"\begin{tabular}") == 2


def test_a_split_with_ao_but_no_po_validation_keeps_its_ao_points_and_adds_the_block():
    # A.O. validated, P.O. not: L_A.O.@ρ is defined, BLA_max is not (validation BLA needs all types).
    doc = _doc([0, 2], [0, 1, 2], [{0.2, 0.5}, {0.8}, {0.8}])
    assert undefined_points(doc) == ["bla_max"]
    table = table_ii_markdown({"pbu": doc})
    row = next(ln for ln in table.splitlines() if ln.startswith("| pbu |")).split(" | ")
    assert row[5] == "0.2*"  # L_A.O.@90: the smallest τ with validation L_A.O. = 1 ≥ 0.90, flagged (not within 0.03)
    assert "no operating point: no P.O. validation cases" in table
    assert "| pbu | 1.000 [0.147, 1.000] @ 0.2 | 1.000 [0.147, 1.000] @ 0.8 | 1.000 [0.147, 1.000] @ 0.8 |" in table
    assert f"{_ci(1, 1)[0]:.3f}" == "0.147"
