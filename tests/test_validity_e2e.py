"""End to end on a tiny generated split, as a user runs it: the six baselines of the shipped suite,
every case what its type says, and every mapper's thresholds running the right way."""

import json
import re
from pathlib import Path

import numpy as np
import pytest

from topobench_sim.check import check_split
from topobench_sim.io.results import read_results
from topobench_sim.io.split import read_split

from tests.conftest import topobench_process

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory, tiny_split):
    tmp = tmp_path_factory.mktemp("e2e")
    suite = tmp / "suite.yaml"  # the shipped suite, on the recipe's (cheap) mapping model
    shipped = (ROOT / "eval" / "topobench.yaml").read_text()
    suite.write_text(re.sub(r"(?m)^model: .*$", "model: seqslam", shipped))
    assert "model: seqslam" in suite.read_text()
    r = topobench_process("evaluate", tiny_split, "--suite", suite, "--out", tmp / "run", "--quiet")
    assert r.returncode == 0, r.stderr
    return tiny_split, tmp / "run"


@pytest.mark.slow
def test_every_case_is_what_its_type_says(tiny_run):
    split_dir, _ = tiny_run
    assert check_split(split_dir) == []
    r = topobench_process("verify", split_dir)
    assert r.returncode == 0 and "no violations" in r.stdout, r.stdout


@pytest.mark.slow
def test_the_share_answered_falls_as_tau_rises_for_every_mapper(tiny_run):
    split_dir, run_dir = tiny_run
    res = read_results(run_dir)
    n = len(read_split(split_dir).cases)
    assert set(res.mappers) == {"gm", "sm-med", "sm-all", "pbu", "fabmap", "ratslam"}
    for name, doc in res.mappers.items():
        answered = np.round(np.array(doc["answered"]) * n).astype(int)
        # The largest rise above the fewest answered at any smaller τ.
        wiggle = int(np.max(answered[1:] - np.minimum.accumulate(answered)[:-1], initial=0))
        # RatSLAM's whole state depends on τ (templates, pose cells): a few cases may come and go.
        allowed = max(3, int(np.ceil(0.05 * n))) if name == "ratslam" else 0
        assert wiggle <= allowed, (name, answered.tolist())
        assert answered[0] >= answered[-1], name
        z = np.load(run_dir / "predictions" / f"{name}.npz")
        assert np.all(np.diff(z["taus"]) > 0)
    assert json.loads((run_dir / "results.json").read_text())["params"]["model"] == "seqslam"
