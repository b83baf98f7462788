"""`topobench assets install`: download the Sweet Home 3D libraries (Debian packages) into the cache."""

from __future__ import annotations

import argparse
from pathlib import Path

from topobench_sim.commands.common import FORCE, QUIET

NAME = "install"
HELP = "download and unpack the Sweet Home 3D libraries the worlds are furnished from"
EXAMPLES = ("topobench assets install", "topobench assets install --from ~/Downloads/sweethome3d-debs",
            "TOPOBENCH_ASSETS=/data/assets topobench assets install")
DESCRIPTION = ("Download the Debian packages sweethome3d-furniture (about 800 models: BlendSwap CC0 and\n"
               "CC-BY 3.0, Kator Legaz, Scopia, Reallusion) and sweethome3d (its jar: 26 photographed\n"
               "textures and the default catalog) at pinned versions and sha256, unpack their libraries\n"
               "in Python (no Java, no dpkg) into $TOPOBENCH_ASSETS, else the cache's assets/ folder,\n"
               "and record them. `make` does it as part of set-up. Outside Debian, the same .sh3f\n"
               "libraries are published by the Sweet Home 3D project: put them (or the .deb files) in a\n"
               "folder and pass --from.")
PARENTS = (FORCE, QUIET)


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--from", dest="source", type=Path, default=None,
                   help="install from a folder of .deb, .sh3f, .sh3t or .jar files instead of downloading")


def run(args: argparse.Namespace) -> int:
    from topobench_sim.assets.install import install, record_entries

    record = install(args.source, force=args.force, progress=not args.quiet)
    entries = record_entries()
    print(f"{len(entries)} libraries in {record.parent} ({sum(e['size'] for e in entries) / 1e6:.0f} MB); "
          f"see them with: topobench assets list")
    return 0
