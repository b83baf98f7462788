"""`topobench vpr list`: the models that can be used here."""

from __future__ import annotations

import argparse

NAME = "list"
HELP = "models that can be used here"
EXAMPLES = ("topobench vpr list",)


def add_arguments(p: argparse.ArgumentParser) -> None:
    pass


def run(args: argparse.Namespace) -> int:
    from topobench_sim.vpr.registry import model_rows

    rows = model_rows()
    head = ("name", "id", "dim", "licence")
    widths = [max(len(r[i]) for r in rows + [head + ("",)]) for i in range(4)]
    print("  ".join(h.ljust(w) for h, w in zip(head, widths)) + "  description")
    for r in rows:
        print("  ".join(c.ljust(w) for c, w in zip(r, widths)) + "  " + r[4])
    return 0
