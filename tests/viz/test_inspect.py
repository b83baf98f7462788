"""Rerun recordings, read back with rerun's own reader: entity paths and frames logged."""

from collections import Counter
from pathlib import Path

import pytest
from rerun.chunk import RrdReader

from topobench_sim.io.results import read_results



from tests.conftest import topobench as run  # noqa: E402  (in-process: the CLI without process start-up)


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    from tests.conftest import EXAMPLE_SPLIT

    out = tmp_path_factory.mktemp("viz") / "run"
    r = run("evaluate", str(EXAMPLE_SPLIT), "--mappers", "gm,ratslam", "--out", str(out), "--quiet", "--model", "reference")
    assert r.returncode == 0, r.stderr
    return out


def rows_per_entity(path: Path) -> Counter:
    """Rows logged on the 'frame' timeline per entity path (static data excluded)."""
    counts = Counter()
    for chunk in RrdReader(str(path)).stream():
        if not chunk.is_static and "frame" in chunk.timeline_names:
            counts[str(chunk.entity_path)] += chunk.num_rows
    return counts


def test_a_case_recording_has_every_view_and_one_test_image_per_step(run_dir, tmp_path):
    out = tmp_path / "case.rrd"
    r = run("inspect", str(run_dir), "--case", "revisit-47-loop", "--mapper", "gm", "--out", str(out))
    assert r.returncode == 0, r.stderr
    rows = rows_per_entity(out)
    for entity in ("/world/keyframes", "/world/test_path", "/graph", "/images/test", "/images/true",
                   "/images/distractor", "/similarity/best", "/similarity/tau", "/decisions", "/case"):
        assert entity in rows, (entity, sorted(rows))
    assert rows["/images/test"] == 10 and rows["/similarity/best"] == 10 and rows["/decisions"] == 10
    reader = RrdReader(str(out))
    assert len(reader.recordings()) == 1


def test_failures_recording_steps_through_every_failed_test_case(run_dir, tmp_path):
    import numpy as np

    from topobench_sim.io.split import read_split
    from topobench_sim.scoring.success import prediction_success
    from tests.conftest import EXAMPLE_SPLIT

    out = tmp_path / "fail.rrd"
    r = run("inspect", str(run_dir), "--failures", "--mapper", "gm", "--op", "ao@0.90", "--out", str(out))
    assert r.returncode == 0, r.stderr
    n = int(r.stdout.split()[0])
    res = read_results(run_dir)
    tau = res.mappers["gm"]["operating_points"]["ao@0.90"]["tau"]
    z = np.load(run_dir / "predictions" / "gm.npz")
    ti = int(np.argmin(np.abs(z["taus"] - tau)))
    split = read_split(EXAMPLE_SPLIT)
    pred = dict(zip(z["case_ids"].tolist(), z["pred"][:, ti].tolist()))
    want = sum(1 for c in split.cases if c.role == "test" and not prediction_success(pred[c.id], c, 3.0))
    assert n == want > 0
    rows = rows_per_entity(out)
    assert rows["/images/test"] == 10 * n and rows["/case"] == n


def test_inspect_errors_are_one_line(run_dir, tmp_path):
    r = run("inspect", str(run_dir), "--case", "no-such-case", "--out", str(tmp_path / "x.rrd"))
    assert r.returncode == 2 and "no such case" in r.stderr and len(r.stderr.strip().splitlines()) == 1
    r = run("inspect", str(run_dir), "--case", "revisit-47-loop", "--mapper", "fabmap", "--out", str(tmp_path / "x.rrd"))
    assert r.returncode == 2 and "not in this run" in r.stderr


def test_recordings_of_the_same_run_log_the_same_data(run_dir, tmp_path):
    """The .rrd bytes carry Rerun's wall-clock stamps; what is logged is the same run after run."""
    from topobench_sim.viz.inspect import recording_digest

    paths = []
    for k, case in enumerate(["revisit-47-loop", "revisit-47-loop", "revisit-14-loop"]):
        paths.append(tmp_path / f"c{k}.rrd")
        r = run("inspect", str(run_dir), "--case", case, "--mapper", "gm", "--out", str(paths[-1]))
        assert r.returncode == 0, r.stderr
    assert recording_digest(paths[0]) == recording_digest(paths[1])
    assert recording_digest(paths[0]) != recording_digest(paths[2])


def test_the_case_panel_names_the_difficulty_factors():
    from dataclasses import replace

    from topobench_sim.io.split import read_split
    from topobench_sim.records import ViewpointGap
    from topobench_sim.viz.inspect import _factor_line
    from tests.conftest import EXAMPLE_SPLIT

    case = next(c for c in read_split(EXAMPLE_SPLIT).cases if c.id == "revisit-14-loop")
    case = replace(case, factors=replace(case.factors, viewpoint_gap=ViewpointGap(0.205663, 32.470893)))
    assert _factor_line(case) == ("aliased extent 4, viewpoint gap 0.21 m, 32.5°, spacing ratio 1.00, "
                                  "day → dusk\n\n")
    assert _factor_line(replace(case, factors=None)) == ""
