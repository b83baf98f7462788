"""What the commands share: the help formatter, parent parsers for the options many commands take,
and the small conversions from options to library arguments. Every choice comes from its registry."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Callable

from topobench_sim.errors import InputError


class Formatter(argparse.RawDescriptionHelpFormatter, argparse.ArgumentDefaultsHelpFormatter):
    """Keep the descriptions' line breaks and show every default that says something (not None, not
    an unset flag, not a required option's)."""

    def _get_help_string(self, action: argparse.Action) -> str | None:
        if action.default is None or action.default is False or action.required:
            return action.help
        return super()._get_help_string(action)


def _parent(add: Callable[[argparse.ArgumentParser], None]) -> Callable[[], argparse.ArgumentParser]:
    def make() -> argparse.ArgumentParser:
        p = argparse.ArgumentParser(add_help=False)
        add(p)
        return p
    return make


FORCE = _parent(lambda p: p.add_argument("--force", action="store_true", help="overwrite the output if it exists"))
QUIET = _parent(lambda p: p.add_argument("--quiet", action="store_true", help="no progress bars"))


def _executor_args(p: argparse.ArgumentParser) -> None:
    from topobench_sim.executor import EXECUTORS

    p.add_argument("--jobs", type=int, default=1, help="work in this many local processes (or Ray CPUs)")
    p.add_argument("--executor", choices=EXECUTORS, default=EXECUTORS[0],
                   help="local processes, or Ray tasks on the instance RAY_ADDRESS names (a local one if unset)")


EXECUTOR = _parent(_executor_args)


def executor(args: argparse.Namespace):
    """The Executor the --jobs and --executor options ask for."""
    from topobench_sim.executor import Executor

    if args.jobs < 1:
        raise InputError("--jobs", f"must be at least 1, got {args.jobs}")
    return Executor(args.executor, args.jobs)


def names(text: str | None) -> list[str]:
    """A comma-separated list of names (empty items dropped)."""
    return [n.strip() for n in (text or "").split(",") if n.strip()]


def path_arg(p: argparse.ArgumentParser, name: str, help: str, required: bool = True) -> None:
    """An `--out`-like path option."""
    p.add_argument(name, type=Path, required=required, default=None, help=help)


def figure_formats(text: str) -> tuple[str, ...]:
    """The figure formats of a `--format png,pdf,svg` option."""
    from topobench_sim.report.plots import FORMATS

    chosen = tuple(names(text))
    bad = [f for f in chosen if f not in FORMATS] or ([] if chosen else ["(none)"])
    if bad:
        raise InputError("--format", f"unknown figure format {bad[0]!r}", f"use {', '.join(FORMATS)}")
    return chosen
