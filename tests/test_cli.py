"""The console script as a whole, as a shell runs it."""

import os
import subprocess
import sys

from topobench_sim.cli import BLAS_THREADS, one_blas_thread

from tests.conftest import TOPOBENCH


def test_a_reader_that_goes_away_ends_the_command_quietly():
    # `topobench recipes list | true`: the reader exits before anything is written; no traceback.
    r = subprocess.run(f"'{TOPOBENCH}' recipes list | true; echo \"${{PIPESTATUS[0]}}\"", shell=True,
                       capture_output=True, text=True, timeout=120, executable="/bin/bash")
    assert "Traceback" not in r.stderr and "BrokenPipe" not in r.stderr, r.stderr
    assert r.stdout.strip() in ("0", "141")
    r = subprocess.run(f"'{TOPOBENCH}' recipes list | head -1", shell=True, capture_output=True, text=True,
                       timeout=120, executable="/bin/bash")
    assert r.stdout.startswith("scene") and len(r.stdout.splitlines()) == 1 and "Traceback" not in r.stderr



def test_a_command_gives_openblas_one_thread_unless_told_otherwise():
    env = {}
    one_blas_thread(env)
    assert env == {"OPENBLAS_NUM_THREADS": "1"}
    for told in ({"OPENBLAS_NUM_THREADS": "4"}, {"OMP_NUM_THREADS": "3"}):
        env = dict(told)
        one_blas_thread(env)
        assert env == told  # the user's count stands
    # The real entry point in a fresh interpreter, where numpy is imported after it: the processes a
    # command spawns inherit the setting.
    code = ("import os, sys; from topobench_sim.cli import main; assert 'numpy' not in sys.modules; "
            "main(['recipes', 'list']); print(os.environ['OPENBLAS_NUM_THREADS'])")
    env = {k: v for k, v in os.environ.items() if k not in BLAS_THREADS}
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, env=env)
    assert r.returncode == 0, r.stderr
    assert r.stdout.splitlines()[-1] == "1"
