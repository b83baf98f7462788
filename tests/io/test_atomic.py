"""Outputs appear whole or not at all, and are never overwritten without force."""

import pytest

from topobench_sim.errors import InputError
from topobench_sim.io.atomic import staged_dir, write_text_atomic


def test_existing_output_is_refused_without_force(tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    (out / "keep.txt").write_text("old")
    with pytest.raises(InputError, match="already exists.*--force"):
        with staged_dir(out):
            pass
    assert (out / "keep.txt").read_text() == "old"


def test_failure_inside_leaves_the_old_output_and_no_temp(tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    (out / "keep.txt").write_text("old")
    with pytest.raises(RuntimeError):
        with staged_dir(out, force=True) as tmp:
            (tmp / "half.txt").write_text("half")
            raise RuntimeError("interrupted")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]
    assert (out / "keep.txt").read_text() == "old"


def test_force_replaces_the_whole_folder(tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    (out / "stale.txt").write_text("old")
    with staged_dir(out, force=True) as tmp:
        (tmp / "new.txt").write_text("new")
    assert sorted(p.name for p in out.iterdir()) == ["new.txt"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]


def test_atomic_file_write_leaves_no_temp(tmp_path):
    write_text_atomic(tmp_path / "a" / "b.txt", "x")
    assert [p.name for p in (tmp_path / "a").iterdir()] == ["b.txt"]


def test_leftovers_of_a_killed_writer_are_removed_on_the_next_write(tmp_path):
    (tmp_path / ".run.tmp-99999").mkdir()
    (tmp_path / ".run.tmp-99999" / "half.txt").write_text("half")
    (tmp_path / ".other.tmp-1").mkdir()
    with staged_dir(tmp_path / "run") as tmp:
        (tmp / "a.txt").write_text("a")
    assert sorted(p.name for p in tmp_path.iterdir()) == [".other.tmp-1", "run"]
