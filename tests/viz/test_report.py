"""`topobench report`: runs side by side in one table, one set of curves, accuracy against ambiguity and\nthe difficulty factors, an HTML page."""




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
