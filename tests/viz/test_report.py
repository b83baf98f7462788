"""`topobench report`: runs side by side in one table, one set of curves, accuracy against ambiguity and
the difficulty factors, an HTML page; a run whose split has no A.O. case shows each type's best over the
τ sweep instead of undefined operating points."""

import shutil
from dataclasses import replace

import pytest
from scipy.stats import beta

from tests.conftest import topobench as run  # noqa: E402  (in-process: the CLI without process start-up)


def test_report_merges_two_runs(tmp_path):
    from tests.conftest import EXAMPLE_SPLIT

    a, b = tmp_path / "run-a", tmp_path / "run-b"
    assert run("evaluate", str(EXAMPLE_SPLIT), "--mappers", "gm", "--out", str(a), "--quiet", "--model", "reference").returncode == 0
    assert run("evaluate", str(EXAMPLE_SPLIT), "--mappers", "sm-med,pbu", "--out", str(b), "--quiet", "--model", "reference").returncode == 0
    out = tmp_path / "report"
    r = run("report", str(a), str(b), "--out", str(out))
    assert r.returncode == 0, r.stderr
    table = (out / "table.md").read_text()
    for row in ("| gm@run-a |", "| sm-med@run-b |", "| pbu@run-b |"):
        assert row in table
    page = (out / "index.html").read_text()
    table_ii = page.split("<h2>Table II</h2>")[1].split("<h2>")[0]
    assert table_ii.count("<tr>") == 4 and page.count("data:image/png;base64,") >= 3
    assert (out / "curves.png").read_bytes()[:4] == b"\x89PNG"
    # Accuracy against the difficulty factors at BLA_max: the figure, and its numbers on the page and beside it.
    assert "<h2>Accuracy against difficulty factors</h2>" in page and "each mapper at its BLA_max threshold" in page
    assert '<a href="factors.md">factors.md</a>' in page and "<td>aliased_extent</td>" in page
    md = (out / "factors.md").read_text()
    assert "| example-split | gm@run-a | aliased_extent | revisits | [0, 1) |" in md
    assert "| example-split | pbu@run-b | condition_pair | A.O. | day → dusk |" in md
    assert (out / "factors.png").read_bytes()[:4] == b"\x89PNG"
    assert any(p.name.startswith("failures-") for p in out.iterdir())


TAUS = (0.2, 0.5, 0.8)


def _hand(c, tau):
    """Hand-written answers. Validation: right everywhere. Test A+P (revisit-14, -17, -19, both variants):
    2/6 at τ 0.2, 4/6 at 0.5 and at 0.8 → best 4/6 at 0.5 (the tie goes to the smaller τ). Test P.O.
    (revisit-23, -26, -29, -33): 8/8 at 0.2, 5/8 at 0.5, 1/8 at 0.8 → best 8/8 at 0.2. Test A.O.: right at 0.5."""
    if c.role == "val":
        return True
    if c.type == "A+P":
        return c.id.startswith("revisit-14") or (tau > 0.2 and c.id.startswith("revisit-17"))
    if c.type == "P.O.":
        return {0.2: True, 0.5: not c.id.startswith("revisit-33") and c.id != "revisit-29-kidnapped",
                0.8: c.id == "revisit-23-loop"}[tau]
    return tau == 0.5


def _evaluate_hand(split_dir, out):
    """`evaluate SPLIT --predictions hand.csv`: the answers of `_hand` (a revisit's true place or −1; for a
    novel case −1 or map index 0), scored as mapper `hand`; what it printed."""
    from topobench_sim.io.split import read_split

    rows = ["case_id,tau,prediction"]
    for c in read_split(split_dir).cases:
        for tau in TAUS:
            ok = _hand(c, tau)
            rows.append(f"{c.id},{tau},{(c.gt[-1][0] if ok else -1) if c.is_revisit else (-1 if ok else 0)}")
    (out.parent / "hand.csv").write_text("\n".join(rows) + "\n")
    r = run("evaluate", split_dir, "--predictions", out.parent / "hand.csv", "--model", "reference", "--out", out,
            "--quiet")
    assert r.returncode == 0, r.stderr
    return r.stdout


@pytest.fixture(scope="module")
def no_ao(tmp_path_factory):
    """The example split without its A.O. cases (as the real corridor: A+P and P.O. only), renamed, and
    two hand-scored runs: run-a on the full split, run-b on this one (with what evaluate printed)."""
    from tests.conftest import EXAMPLE_SPLIT
    from topobench_sim.io.split import read_split, write_split_files
    from topobench_sim.records import Split

    tmp = tmp_path_factory.mktemp("no-ao")
    full = read_split(EXAMPLE_SPLIT)
    shutil.copytree(EXAMPLE_SPLIT, tmp / "split", ignore=shutil.ignore_patterns("predictions.csv", "outcomes.csv"))
    write_split_files(Split(replace(full.params, name="no-ao"), tuple(c for c in full.cases if c.type != "A.O."),
                            full.recipe), tmp / "split")
    _evaluate_hand(EXAMPLE_SPLIT, tmp / "run-a")
    (tmp / "printed.md").write_text(_evaluate_hand(tmp / "split", tmp / "run-b"))
    return tmp


def _cell(k, n, tau):
    lo = 0.0 if k == 0 else beta.ppf(0.025, k + 0.5, n - k + 0.5)
    hi = 1.0 if k == n else beta.ppf(0.975, k + 0.5, n - k + 0.5)
    return f"{k / n:.3f} [{lo:.3f}, {hi:.3f}] @ {tau}"


def test_a_run_without_ao_cases_shows_each_types_best_over_the_sweep(no_ao):
    table = (no_ao / "run-b" / "table.md").read_text()
    assert (no_ao / "printed.md").read_text().startswith(table)  # what evaluate prints is table.md
    row = f"| hand | {_cell(4, 6, 0.5)} | {_cell(8, 8, 0.2)} | — |"
    assert row == "| hand | 0.667 [0.286, 0.923] @ 0.5 | 1.000 [0.738, 1.000] @ 0.2 | — |"
    assert row in table.splitlines() and "no operating point: no A.O. validation cases" in table
    assert "| hand |" + " — |" * 15 in table  # the operating points stay undefined; no BLA is invented
    tex = (no_ao / "run-b" / "table.tex").read_text()
    assert r"hand & \makecell{0.667\\ \scriptsize[0.29, 0.92]\\ \scriptsize$\tau = 0.5$}" in tex


def test_a_two_run_report_with_a_run_without_ao_cases_works_in_a_browser(no_ao):
    from topobench_sim.report.browser import check_page

    out = no_ao / "report"
    r = run("report", no_ao / "run-a", no_ao / "run-b", "--out", out)
    assert r.returncode == 0, r.stderr
    table = (out / "table.md").read_text()
    head, block = table.split("### Best over the τ sweep")
    a_row = next(ln for ln in (no_ao / "run-a" / "table.md").read_text().splitlines() if ln.startswith("| hand |"))
    assert a_row.replace("| hand |", "| hand@run-a |") in head.splitlines()  # run-a's points as they were
    assert f"| hand@run-b | {_cell(4, 6, 0.5)} | {_cell(8, 8, 0.2)} | — |" in block and "hand@run-a" not in block
    assert r"hand@run-b & \makecell{0.667" in (out / "table.tex").read_text()
    page = (out / "index.html").read_text()
    assert "<h4>Best over the τ sweep (no operating point: no A.O. validation cases)</h4>" in page
    assert f"<td>{_cell(4, 6, 0.5)}</td>" in page
    check = check_page(out / "index.html", no_ao / "page.png", 1280, 900)
    assert check.problems == (), check.problems
