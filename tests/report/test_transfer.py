"""`topobench transfer` on two runs made from hand-written predictions: every k/n, interval and
verdict it prints was worked out by hand (intervals: quantiles of Beta(k + ½, n − k + ½), checked
with scipy), and bad input is one line and exit 2."""

import json
import shutil

import pytest
from scipy.stats import beta

from tests.conftest import EXAMPLE_SPLIT, as_schema_2, topobench
from topobench_sim.io.split import read_split, write_split_files
from topobench_sim.records import Split

TAUS = (0.2, 0.8)


def _write_predictions(path, split, answer):
    """One row per case and τ; `answer(case, tau)` is True (success) or False (failure)."""
    rows = ["case_id,tau,prediction"]
    for c in split.cases:
        for tau in TAUS:
            ok = answer(c, tau)
            pred = (c.gt[-1][0] if ok else -1) if c.is_revisit else (-1 if ok else 0)
            rows.append(f"{c.id},{tau},{pred}")
    path.write_text("\n".join(rows) + "\n")


def _a(c, tau):
    """Run A: validation makes τ = 0.8 both operating points (A.O. validation fails at 0.2); on the test
    cases, at either τ: A+P 0/6, P.O. at r < 0.5 5/6, P.O. at 0.5 ≤ r < 0.7 2/2, A.O. 6/6."""
    if c.role == "val":
        return c.type != "A.O." or tau == 0.8
    if c.type == "A+P":
        return False
    return c.id != "revisit-33-kidnapped"


def _b(c, tau):
    """Run B (the split without revisit-26): validation makes τ = 0.2 its operating points (its A+P
    validation fails at 0.8). Test cases at 0.8: A+P 6/6, P.O. r < 0.5 4/4, 0.5 ≤ r < 0.7 0/2, A.O. 6/6;
    at 0.2: A+P 3/6, P.O. 2/4 and 0/2, A.O. 0/6."""
    if c.role == "val":
        return c.type != "A+P" or tau == 0.2
    if c.type == "A.O.":
        return tau == 0.8
    if c.type == "P.O." and c.ratio >= 0.5:
        return False
    if tau == 0.8:
        return True
    return c.id in ("revisit-14-loop", "revisit-14-kidnapped", "revisit-17-loop", "revisit-23-loop", "revisit-23-kidnapped")


def _cell(k, n):
    lo = 0.0 if k == 0 else beta.ppf(0.025, k + 0.5, n - k + 0.5)
    hi = 1.0 if k == n else beta.ppf(0.975, k + 0.5, n - k + 0.5)
    return f"{k}/{n} [{lo:.3f}, {hi:.3f}]"


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("transfer")
    full = read_split(EXAMPLE_SPLIT)
    shutil.copytree(EXAMPLE_SPLIT, tmp / "split-b")
    sub = Split(full.params, tuple(c for c in full.cases if not c.id.startswith("revisit-26")), full.recipe)
    write_split_files(sub, tmp / "split-b")
    for name, split_dir, split, answer in (("a", EXAMPLE_SPLIT, full, _a), ("b", tmp / "split-b", sub, _b)):
        _write_predictions(tmp / "hand.csv", split, answer)
        r = topobench("evaluate", split_dir, "--predictions", tmp / "hand.csv", "--model", "reference",
                      "--out", tmp / f"run-{name}", "--quiet")
        assert r.returncode == 0, r.stderr
    return tmp


def test_transfer_prints_the_hand_worked_bins(runs):
    r = topobench("transfer", runs / "run-a", runs / "run-b", "--out", runs / "transfer")
    assert r.returncode == 0, r.stderr
    # Both operating points fall on τ = 0.8 in A and 0.2 in B, so both tables hold the same rows.
    rows = [f"| hand | r | [0, 0.5) | {_cell(5, 6)} | {_cell(4, 4)} | too few | {_cell(2, 4)} | too few |",
            f"| hand | r | [0.5, 0.7) | {_cell(2, 2)} | {_cell(0, 2)} | too few | {_cell(0, 2)} | too few |",
            f"| hand | r | [0.9, 1) | {_cell(0, 6)} | {_cell(6, 6)} | differ | {_cell(3, 6)} | agree |",
            f"| hand | S⁻ | [0.8, 1] | {_cell(6, 6)} | {_cell(6, 6)} | agree | {_cell(0, 6)} | differ |"]
    assert rows[2] == "| hand | r | [0.9, 1) | 0/6 [0.000, 0.330] | 6/6 [0.670, 1.000] | differ | 3/6 [0.167, 0.833] | agree |"
    for point in ("## BLA_max", "## L_A.O.@90"):
        table = r.stdout.split(point + "\n")[1].strip().split("\n\n")[0]
        assert table.splitlines()[2:] == rows, table
    doc = json.loads((runs / "transfer" / "transfer.json").read_text())
    for mode in ("own", "a_on_b"):
        for point in ("bla_max", "ao@0.90"):
            assert doc["summary"][mode][point]["agreement"] == {"agree": 1, "differ": 1, "too few": 2, "share": 0.5}
            # One mapper: no ordering to compare.
            assert doc["summary"][mode][point]["kendall"]["BLA"]["tau"] is None
    own = next(c for c in doc["comparisons"] if c["mode"] == "own" and c["point"] == "bla_max")
    assert (own["tau_a"], own["tau_b"]) == (0.8, 0.2)
    assert own["b"]["types"]["A+P"] == {"k": 3, "n": 6, "rate": 0.5, "ci": pytest.approx([0.167, 0.833], abs=5e-4)}
    assert "| share agreeing |" in r.stdout and "| 50% |" in r.stdout
    assert (runs / "transfer" / "transfer.png").read_bytes()[:4] == b"\x89PNG"


def test_the_transfer_legend_covers_no_panel(runs):
    from tests.report.test_legends import legend_overlaps
    from topobench_sim.report.plots import _pyplot
    from topobench_sim.report.transfer import transfer, transfer_plot

    fig = transfer_plot(transfer(runs / "run-a", runs / "run-b", progress=False))
    assert legend_overlaps(fig) == [] and [t.get_text() for t in fig.legends[0].get_texts()] == [
        "A", "B at A's τ", "B at B's τ"]
    _pyplot().close(fig)


def test_bad_input_is_one_line_and_exit_2(runs, tmp_path):
    def refused(*args):
        r = topobench("transfer", *args)
        assert r.returncode == 2 and r.stderr.startswith("topobench: error: ") and len(r.stderr.splitlines()) == 1, r
        return r.stderr

    # No mapper in common: a run of another mapper on the same split.
    r = topobench("evaluate", EXAMPLE_SPLIT, "--mappers", "gm", "--model", "reference", "--out", tmp_path / "gm", "--quiet")
    assert r.returncode == 0, r.stderr
    assert "no mapper in common" in refused(runs / "run-a", tmp_path / "gm")
    # Bins that hold nothing: edges that no test case falls in.
    assert "no ambiguity bin holds test cases of both" in refused(runs / "run-a", runs / "run-b", "--r-edges", "5,6",
                                                                    "--s-edges", "0.1,0.2")
    assert "ascending" in refused(runs / "run-a", runs / "run-b", "--r-edges", "1,0.5")
    # Splits typed with different models.
    other = tmp_path / "split-other"
    shutil.copytree(EXAMPLE_SPLIT, other)
    doc = json.loads((other / "split.json").read_text())
    doc["model"] = "another-model+pw64-0123abcd"
    (other / "split.json").write_text(json.dumps(doc))
    results = json.loads((runs / "run-b" / "results.json").read_text())
    results["params"]["splits"] = [str(other)]
    shutil.copytree(runs / "run-b", tmp_path / "run-other")
    (tmp_path / "run-other" / "results.json").write_text(json.dumps(results))
    line = refused(runs / "run-a", tmp_path / "run-other")
    assert "typed with another-model+pw" in line and "--retype" in line
    assert not (tmp_path / "out").exists()
    assert refused(runs / "run-a", runs / "run-b", "--out", runs / "transfer")  # exists, no --force


def test_onto_a_split_without_a_o_cases_only_a_s_thresholds_apply(runs, tmp_path):
    # B without A.O. cases (as a real corridor, whose every query frame revisits the map): its operating
    # points are undefined, so only A's thresholds are applied to it, and the note says so.
    full = read_split(EXAMPLE_SPLIT)
    shutil.copytree(EXAMPLE_SPLIT, tmp_path / "split-c")
    sub = Split(full.params, tuple(c for c in full.cases if c.type != "A.O."), full.recipe)
    write_split_files(sub, tmp_path / "split-c")
    _write_predictions(tmp_path / "hand.csv", sub, _a)
    r = topobench("evaluate", tmp_path / "split-c", "--predictions", tmp_path / "hand.csv", "--model", "reference",
                  "--out", tmp_path / "run-c", "--quiet")
    assert r.returncode == 0, r.stderr
    r = topobench("transfer", runs / "run-a", tmp_path / "run-c", "--out", tmp_path / "transfer")
    assert r.returncode == 0, r.stderr
    doc = json.loads((tmp_path / "transfer" / "transfer.json").read_text())
    assert {c["mode"] for c in doc["comparisons"]} == {"a_on_b"}
    assert any("only A's thresholds on B" in n for n in doc["notes"]) and "only A's thresholds on B" in r.stdout
    for point, per in doc["summary"]["a_on_b"].items():
        if point != "all points":
            assert per["kendall"]["BLA"]["tau"] is None  # BLA needs A.O. cases, which B lacks


def test_a_report_of_two_sources_carries_the_transfer_and_works_in_a_browser(runs):
    from topobench_sim.report.browser import check_page

    r = topobench("report", runs / "run-a", runs / "run-b", "--out", runs / "report")
    assert r.returncode == 0, r.stderr
    page = (runs / "report" / "index.html").read_text()
    assert "<h2>Transfer: run-a → run-b</h2>" in page and "share agreeing" in page
    table = (runs / "report" / "table.md").read_text()  # each run's own test cases (B lacks revisit-26)
    assert "Test cases: run-a A+P 6, P.O. 8, A.O. 6; run-b A+P 6, P.O. 6, A.O. 6." in table
    assert json.loads((runs / "report" / "transfer.json").read_text())["summary"]["own"]["bla_max"]["agreement"]["share"] == 0.5
    # Headless Chromium: no console error or failed request, every image decodes, every link resolves.
    check = check_page(runs / "report" / "index.html", runs / "page.png", 1280, 900)
    assert check.problems == (), check.problems
    assert check.images >= 4 and check.links >= 4 and check.size == (1280, 900)
    # The same check catches what breaks a page.
    broken = runs / "report" / "broken.html"
    broken.write_text(page.replace("</body>", '<img src="gone.png"><a href="missing.md">x</a>'
                                              '<script>console.error("boom")</script></body>'))
    problems = " | ".join(check_page(broken, runs / "broken.png").problems)
    for what in ("console error: boom", "gone.png did not decode", "missing.md", "failed request"):
        assert what in problems, problems


@pytest.mark.slow
def test_runs_typed_by_other_models_are_refused_unless_re_typed(runs, tiny_split):
    # A: GM on the tiny split (typed with the tiny recipe's VLAD model, dinov2s-b6-vlad-small); B: GM on
    # the example split (typed with its own synthetic descriptors). Re-typed with A's model — its
    # vocabulary fitted on B's map traversal — B's windows are measured again by the kernel; one bin per
    # measure takes whatever is left.
    for name, split in (("tiny-gm", tiny_split), ("example-gm", EXAMPLE_SPLIT)):
        r = topobench("evaluate", split, "--mappers", "gm", "--model", "reference", "--out", runs / name, "--quiet")
        assert r.returncode == 0, r.stderr
    r = topobench("transfer", runs / "tiny-gm", runs / "example-gm")
    assert r.returncode == 2 and len(r.stderr.splitlines()) == 1 and "--retype" in r.stderr, r.stderr
    r = topobench("transfer", runs / "tiny-gm", runs / "example-gm", "--retype", "--r-edges", "0,inf",
                  "--s-edges", "0,1", "--out", runs / "retyped", "--quiet")
    assert r.returncode == 0, r.stderr
    doc = json.loads((runs / "retyped" / "transfer.json").read_text())
    note = next(n for n in doc["notes"] if n.startswith("B's test cases re-typed with dinov2s-b6-vlad-small ("))
    kept = int(note.split(": ")[1].split(" kept")[0])
    assert 0 < kept and sum(r["b"]["n"] for c in doc["comparisons"][:1] for r in c["bins"]) == kept


def test_transfer_by_a_factor_bins_by_it(runs):
    # The example split's aliased extents (tests/io/test_split.py): P.O. 0; A+P revisit-14 4, -17 7,
    # -19 9; A.O. side-24 6, -27 9, -29 9. Default edges 0, 1, 2, 3, 5, 9. A at τ = 0.8 and B at 0.8 and
    # at its own 0.2 (_a, _b): P.O. A 7/8, B 4/6 and 2/6; revisit-14 A 0/2, B 2/2 and 2/2; -17 and -19
    # A 0/4, B 4/4 and 1/4 (only revisit-17-loop at 0.2); A.O. A 6/6, B 6/6 and 0/6.
    from topobench_sim.scoring.rates import Rate
    from topobench_sim.scoring.transfer import verdict

    r = topobench("transfer", runs / "run-a", runs / "run-b", "--bin-by", "aliased_extent", "--out", runs / "by-extent")
    assert r.returncode == 0, r.stderr
    assert "Test cases in bins of aliased_extent (revisits and A.O. apart" in r.stdout

    def row(by, label, a, b, own):
        v, w = verdict(Rate(*a), Rate(*b)), verdict(Rate(*a), Rate(*own))
        return f"| hand | aliased_extent of {by} | {label} | {_cell(*a)} | {_cell(*b)} | {v} | {_cell(*own)} | {w} |"

    rows = [row("revisits", "[0, 1)", (7, 8), (4, 6), (2, 6)), row("revisits", "[3, 5)", (0, 2), (2, 2), (2, 2)),
            row("revisits", "[5, 9]", (0, 4), (4, 4), (1, 4)), row("A.O.", "[5, 9]", (6, 6), (6, 6), (0, 6))]
    assert [x.split(" | ")[5] for x in rows] == ["agree", "too few", "too few", "agree"]  # A against B at A's τ
    table = r.stdout.split("## BLA_max\n")[1].strip().split("\n\n")[0]
    assert table.splitlines()[2:] == rows, table
    doc = json.loads((runs / "by-extent" / "transfer.json").read_text())
    assert doc["bin_by"] == "aliased_extent" and doc["edges"]["r"] == [0, 1, 2, 3, 5, 9]
    first = doc["comparisons"][0]["bins"][0]
    assert (first["measure"], first["group"], first["label"]) == ("aliased_extent of revisits", "revisits", "[0, 1)")
    # --edges replaces the defaults; the viewpoint gap bins revisits only (A.O. cases have none).
    r = topobench("transfer", runs / "run-a", runs / "run-b", "--bin-by", "lateral_m", "--edges", "0,0.5")
    assert r.returncode == 0, r.stderr
    table = r.stdout.split("## BLA_max\n")[1].strip().split("\n\n")[0]
    assert [x.split(" | ")[1:3] for x in table.splitlines()[2:]] == [["lateral_m of revisits", "[0, 0.5]"]]


def test_binning_by_a_factor_refuses_what_cannot_be_binned(runs, tmp_path):
    def refused(*args):
        r = topobench("transfer", runs / "run-a", *args)
        assert r.returncode == 2 and len(r.stderr.splitlines()) == 1, r
        return r.stderr

    assert "pass --bin-by FACTOR" in refused(runs / "run-b", "--edges", "0,1,9")
    assert "pass --edges for the factor's edges" in refused(runs / "run-b", "--bin-by", "yaw_deg", "--r-edges", "0,1")
    assert "ascending" in refused(runs / "run-b", "--bin-by", "yaw_deg", "--edges", "5,1")
    r = topobench("transfer", runs / "run-a", runs / "run-b", "--bin-by", "condition_pair")  # argparse's refusal
    assert r.returncode == 2 and "invalid choice: 'condition_pair'" in r.stderr
    # A run over a split of schema 2 has no factors to bin by.
    old = as_schema_2(EXAMPLE_SPLIT, tmp_path / "old")
    results = json.loads((runs / "run-a" / "results.json").read_text())
    results["params"]["splits"] = [str(old)]
    shutil.copytree(runs / "run-a", tmp_path / "run-old")
    (tmp_path / "run-old" / "results.json").write_text(json.dumps(results))
    assert "store no difficulty factors (schema 2)" in refused(tmp_path / "run-old", "--bin-by", "spacing_ratio")
    assert topobench("transfer", runs / "run-a", tmp_path / "run-old").returncode == 0  # by ambiguity it still works
