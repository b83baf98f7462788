"""`topobench recipes list`: every shipped recipe by kind and name."""

from __future__ import annotations

import argparse

NAME = "list"
HELP = "the shipped scenes, generators and suites"
EXAMPLES = ("topobench recipes list",)


def add_arguments(p: argparse.ArgumentParser) -> None:
    pass


def run(args: argparse.Namespace) -> int:
    from topobench_sim.recipes import listing

    rows = listing()
    width = max(len(name) for _, name, _ in rows)
    for kind, name, text in rows:
        print(f"{kind:<10}{name:<{width + 2}}{text}")
    return 0
