"""The console script as a whole, as a shell runs it."""

import subprocess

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
