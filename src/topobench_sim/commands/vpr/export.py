"""`topobench vpr export`: MegaLoc or BoQ as ONNX plus sidecar, on a machine with torch and internet."""

from __future__ import annotations

import argparse
from pathlib import Path

NAME = "export"
HELP = "export MegaLoc or BoQ to ONNX (needs torch + internet)"
EXAMPLES = ("topobench vpr export megaloc --out models/",)
DESCRIPTION = ("Run on a machine with torch and internet; copy the .onnx and .json here and\n"
               "use the .onnx path as --model.")


def add_arguments(p: argparse.ArgumentParser) -> None:
    from topobench_sim.vpr.export import RECIPES

    p.add_argument("name", choices=tuple(RECIPES))
    p.add_argument("--out", type=Path, required=True, help="folder for NAME.onnx and NAME.json")


def run(args: argparse.Namespace) -> int:
    from topobench_sim.vpr.export import export

    path = export(args.name, args.out)
    print(f"wrote {path} and {path.with_suffix('.json')}")
    return 0
