"""`topobench assets list`: the installed libraries, their models per category, licences and digests."""

from __future__ import annotations

import argparse

NAME = "list"
HELP = "installed asset libraries: models per category, licences, sha256"
EXAMPLES = ("topobench assets list", "topobench assets list --category Office",
            "topobench assets list --category 'Doors and windows' --library Scopia")


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--category", default=None, help="list the models of this category (with keys to use in recipes)")
    p.add_argument("--library", default=None, help="only this library")


def run(args: argparse.Namespace) -> int:
    from topobench_sim.assets import load_assets
    from topobench_sim.errors import InputError

    assets = load_assets()
    libs = {n: lib for n, lib in assets.libraries.items() if args.library in (None, n)}
    if not libs:
        raise InputError(args.library, "no such library installed", f"installed: {', '.join(assets.libraries)}")
    if args.category:
        rows = [m for lib in libs.values() for m in lib.models.values() if m.category.lower() == args.category.lower()]
        if not rows:
            cats = sorted({m.category for lib in libs.values() for m in lib.models.values()})
            raise InputError(args.category, "no models in this category", f"categories: {', '.join(cats)}")
        for m in rows:
            size = f"{m.width * 100:.0f}×{m.depth * 100:.0f}×{m.height * 100:.0f} cm"
            print(f"{m.key:60s}  {m.name[:28]:28s}  {size:18s}  {m.creator}")
        return 0
    for name, lib in libs.items():
        cats: dict[str, int] = {}
        for m in lib.models.values():
            cats[m.category] = cats.get(m.category, 0) + 1
        print(f"{name}: {len(lib.models)} models, {len(lib.textures)} textures  sha256 {lib.sha256}")
        print(f"  licence: {lib.licence}")
        if cats:
            print("  " + ", ".join(f"{c} {n}" for c, n in sorted(cats.items())))
    return 0
