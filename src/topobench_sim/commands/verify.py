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
DESCRIPTION = ("Hash every file of a split and compare it with the split's own manifest.json, or\n"
               "with a pinned manifest (one digest per traversal) such as the one shipped for the\n"
               "full benchmark; --pin writes that compact form. Then re-check every case from the\n"
               "traversals' poses and the typing model's descriptors (not from cases.jsonl's gt):\n"
               "the novelty of A.O. windows, the pose ground truth of revisits, the types, and roles\n"
               "that never share a place. One line per difference or violation; exit 1 if any.")
PARENTS = (FORCE,)


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("split", type=Path)
    p.add_argument("--against", default=None, help="pinned manifest: a path, or the shipped recipe it pins "
                   "(topobench-sim); default: the split's manifest.json")
    p.add_argument("--pin", type=Path, default=None, help="write the split's pinned manifest here instead")


def run(args: argparse.Namespace) -> int:
    from topobench_sim.check import verify_split
    from topobench_sim.io.manifest import write_pinned

    if args.pin is not None:
        pinned = write_pinned(args.split, args.pin, args.force)
        print(f"pinned {len(pinned['groups'])} entries ({pinned['files']} files) of {args.split} → {args.pin}")
        return 0
    from topobench_sim.recipes import pinned_manifest

    lines, ok = verify_split(args.split, pinned_manifest(args.against) if args.against else None)
    for line in lines:
        print(line)
    return 0 if ok else 1
