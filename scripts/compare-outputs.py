"""Compare two output folders of `make demo` (or any two runs) file by file: every file must be
byte-identical, but run.json (host and wall time, by design) and .rrd recordings, whose logged
data is compared instead (Rerun stamps wall-clock times into the bytes).

Run: .venv/bin/python scripts/compare-outputs.py out/demo out/demo-again
"""

from __future__ import annotations

import argparse
import hashlib
import sys
from pathlib import Path

from topobench_sim.viz.inspect import recording_digest


def files(root: Path) -> dict[str, Path]:
    return {p.relative_to(root).as_posix(): p for p in sorted(root.rglob("*")) if p.is_file()}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("a", type=Path, help="one output folder")
    ap.add_argument("b", type=Path, help="the other")
    args = ap.parse_args()
    a, b = args.a, args.b
    for folder in (a, b):
        if not folder.is_dir():
            ap.error(f"{folder}: not a folder")
    fa, fb = files(a), files(b)
    problems = [f"only in {a}: {k}" for k in sorted(set(fa) - set(fb))]
    problems += [f"only in {b}: {k}" for k in sorted(set(fb) - set(fa))]
    same = skipped = 0
    for k in sorted(set(fa) & set(fb)):
        if k.endswith("run.json"):
            skipped += 1
            continue
        if k.endswith(".rrd"):
            equal = recording_digest(fa[k]) == recording_digest(fb[k])
        else:
            equal = hashlib.sha256(fa[k].read_bytes()).digest() == hashlib.sha256(fb[k].read_bytes()).digest()
        if equal:
            same += 1
        else:
            problems.append(f"differs: {k}")
    for line in problems:
        print(line)
    print(f"{same} files identical, {len(problems)} differences, {skipped} run.json left out (wall time by design)")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
