"""`topobench import FORMAT ROOT`: a real dataset in its published layout → a traversal folder.

The options come from the adapters' registry: each format lists the importer options it takes."""

from __future__ import annotations

import argparse
from pathlib import Path

from topobench_sim.commands.common import FORCE

NAME = "import"
HELP = "read a real dataset into a traversal folder"
EXAMPLES = ("topobench import openloris data/office1-1 --out traversals/office1-1",
            "topobench import kitti data/kitti --sequence 05 --out traversals/kitti-05 --stride-m 1",
            "topobench import habitat hm3d/val/00800-TEEsavR23oF/TEEsavR23oF.basis.glb --poses traj.txt --out traversals/hm3d-800 --renderer habitat")
DESCRIPTION = ("Read a dataset in its published layout (docs/datasets.md): images associated with\n"
               "ground truth by time (interpolation and slerp, 0.5 s gap limit), yaw from the\n"
               "orientation or from travel, our z-up frame, travelled distance; every dropped\n"
               "frame is reported.")
PARENTS = (FORCE,)


def add_arguments(p: argparse.ArgumentParser) -> None:
    from topobench_sim.adapters import formats

    specs = formats()
    p.add_argument("format", choices=tuple(specs), help="dataset format (listed above)")
    p.description += "\n\nformats:\n" + "\n".join(f"  {n:<10} {f.summary}" for n, f in specs.items())
    p.add_argument("root", type=Path, help="the dataset (sequence) folder, bag or scene")
    p.add_argument("--out", type=Path, required=True, help="traversal folder to write")
    p.add_argument("--stride-m", type=float, default=None, help="keep one frame per this many metres of travel")
    seen: dict[str, list] = {}
    for name, f in specs.items():
        for o in f.options:
            seen.setdefault(o.flag, []).append((name, o))
    for flag, uses in seen.items():
        o = uses[0][1]
        helps = {u.help for _, u in uses}
        text = (f"{o.help} ({', '.join(n for n, _ in uses)})" if len(helps) == 1
                else "; ".join(f"{n}: {u.help}" for n, u in uses))
        p.add_argument(flag, dest=o.name, type=o.type, default=argparse.SUPPRESS, choices=o.choices,
                       help=text)  # unset: the format's own default


def run(args: argparse.Namespace) -> int:
    from topobench_sim.adapters import formats, import_traversal

    spec = formats()[args.format]
    options = {o.name: getattr(args, o.name, None) for f in formats().values() for o in f.options}
    trav, report = import_traversal(spec.name, args.root, args.out, options, force=args.force, stride_m=args.stride_m)
    for line in report.lines():
        print(line)
    print(f"{trav.name}: {len(trav.frames)} frames, {trav.frames[-1].s:.1f} m → {args.out}")
    return 0
