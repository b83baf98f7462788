"""Atomic writes: a file or a whole output folder appears complete or not at all."""

from __future__ import annotations

import json
import os
import shutil
from contextlib import contextmanager
from pathlib import Path
from typing import Iterator

from topobench_sim.errors import InputError


def link_or_copy(src: str | Path, dst: str | Path) -> None:
    """Hard-link a file where the file system allows it (no second copy of a dataset), else copy it."""
    try:
        os.link(src, dst)
    except OSError:
        shutil.copy2(src, dst)


def write_bytes_atomic(path: Path, data: bytes) -> None:
    """Write `data` to `path` through a temporary sibling and a rename, so readers never see half a file."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    try:
        with open(tmp, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def write_text_atomic(path: Path, text: str) -> None:
    """Write UTF-8 text atomically."""
    write_bytes_atomic(path, text.encode("utf-8"))


def dumps_json(obj: object) -> str:
    """The one JSON style of the project: indented, key order kept, newline-terminated, no NaN."""
    return json.dumps(obj, indent=2, allow_nan=False) + "\n"


def write_json_atomic(path: Path, obj: object) -> None:
    """Write a JSON document atomically in the project's style."""
    write_text_atomic(path, dumps_json(obj))


def remove_stale_temporaries(folder: Path, name: str = "*") -> None:
    """Remove what a killed writer left behind (`.NAME.tmp-PID`, `.NAME.old-PID`) so a re-run starts clean."""
    for pattern in (f".{name}.tmp-*", f".{name}.old-*"):
        for p in Path(folder).glob(pattern):
            shutil.rmtree(p, ignore_errors=True) if p.is_dir() else p.unlink(missing_ok=True)


def refuse_overwrite(path: Path, force: bool) -> None:
    """Fail with one line when `path` exists and the user did not ask to overwrite it."""
    if Path(path).exists() and not force:
        raise InputError(path, "already exists", "pass --force to overwrite it")


@contextmanager
def staged_dir(path: Path, force: bool = False) -> Iterator[Path]:
    """Yield a temporary folder that replaces `path` only when the block finishes without error.

    An existing `path` is refused unless `force`; on error the temporary folder is removed
    and whatever was at `path` before is left untouched.
    """
    path = Path(path)
    refuse_overwrite(path, force)
    path.parent.mkdir(parents=True, exist_ok=True)
    remove_stale_temporaries(path.parent, path.name)
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    tmp.mkdir()
    try:
        yield tmp
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    old = path.with_name(f".{path.name}.old-{os.getpid()}")
    if path.exists():
        os.replace(path, old)
    os.replace(tmp, path)
    if old.exists():
        shutil.rmtree(old) if old.is_dir() else old.unlink()
