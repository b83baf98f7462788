"""`topobench verify`: a split against its manifest (or a pinned one), and every case against DESIGN §3."""

from __future__ import annotations

import argparse
from pathlib import Path

from topobench_sim.commands.common import FORCE

NAME = "verify"
HELP = "check a split's files and re-check every case against DESIGN §3"
EXAMPLES = ("topobench verify out/sim --against generators/topobench-sim.manifest.json",
            "topobench verify out/demo/split",
            "topobench verify out/sim --pin generators/topobench-sim.manifest.json --force")
DESCRIPTION = ("Compare a split with a pin (--against; the shipped one for the full benchmark, or one\n"
               "written with --pin) in three levels: identical (every file's sha256), equivalent (the\n"
               "same traversal bytes and the same cases — ids, types, roles, variants, frames, ground\n"
               "truth — with every descriptor, S⁺, S⁻ and ratio within the tolerance of\n"
               "docs/protocol.md), or different, naming each case or file that differs. Without\n"
               "--against, hash every file against the split's own manifest.json. Then re-check every\n"
               "case from the traversals' poses and the typing model's descriptors (not from\n"
               "cases.jsonl's gt): the novelty of A.O. windows, the pose ground truth of revisits, the\n"
               "types, and roles that never share a place. Exit 1 if different or any violation.")
PARENTS = (FORCE,)


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("split", type=Path)
    p.add_argument("--against", default=None, help="pinned manifest: a path, or the shipped recipe it pins "
                   "(topobench-sim); default: the split's manifest.json")
    p.add_argument("--pin", type=Path, default=None, help="write the split's pin here instead (and its row "
                   "sketches beside it, .npz)")


def run(args: argparse.Namespace) -> int:
    from topobench_sim.check import verify_split
    from topobench_sim.io.manifest import write_pinned

    if args.pin is not None:
        pinned = write_pinned(args.split, args.pin, args.force)
        print(f"pinned {len(pinned['groups'])} entries ({pinned['files']} files), {len(pinned['cases'])} cases and "
              f"{len(pinned['descriptors'])} descriptor files of {args.split} → {args.pin}")
        return 0
    from topobench_sim.recipes import pinned_manifest

    lines, ok = verify_split(args.split, pinned_manifest(args.against) if args.against else None)
    for line in lines:
        print(line)
    return 0 if ok else 1
