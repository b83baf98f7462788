"""The `topobench` command: assembles the subcommands of `topobench_sim.commands`, runs the chosen one.
Bad input exits 2 with one line."""

from __future__ import annotations

import argparse
import logging
import os
import sys
from types import ModuleType

from topobench_sim.version import __version__
from topobench_sim.commands import GROUPS, TOP
from topobench_sim.commands.common import Formatter
from topobench_sim.errors import InputError

FLOW = ("the whole flow (what `make demo` runs):\n"
        "  topobench generate demo --out out/demo/split --jobs 2\n"
        "  topobench evaluate out/demo/split --suite topobench --out out/demo/run --jobs 2\n"
        "  topobench inspect out/demo/run --failures --mapper gm --out out/demo/failures-gm.rrd\n"
        "  topobench report out/demo/run --out out/demo/report\n"
        "each command's --help has its own examples")


def _add(sub, cmd: ModuleType, words: frozenset[str] | None) -> None:
    """One command module as a subcommand: its help, description, examples, parent options and arguments
    (the arguments only when `words`, the command line, names it: building every parser would import
    every command's libraries, and `topobench score` should start in a fraction of a second)."""
    examples = cmd.EXAMPLES
    epilog = ("example:\n" if len(examples) == 1 else "examples:\n") + "\n".join(f"  {e}" for e in examples)
    description = getattr(cmd, "DESCRIPTION", "") or cmd.HELP[:1].upper() + cmd.HELP[1:] + "."
    p = sub.add_parser(cmd.NAME, parents=[make() for make in getattr(cmd, "PARENTS", ())], formatter_class=Formatter,
                       help=cmd.HELP, description=description, epilog=epilog)
    if words is None or cmd.NAME in words:
        cmd.add_arguments(p)
    p.set_defaults(func=cmd.run)


def build_parser(argv: list[str] | None = None) -> argparse.ArgumentParser:
    """The argument parser of every subcommand, each with an example in its help; given `argv`, only
    the subcommand it names gets its arguments."""
    words = None if argv is None else frozenset(argv)
    parser = argparse.ArgumentParser(prog="topobench", formatter_class=Formatter,
                                     description="Benchmark topological mappers under perceptual aliasing.", epilog=FLOW)
    parser.add_argument("--version", action="version", version=f"topobench {__version__}")
    parser.add_argument("-v", "--verbose", action="store_true", help="log progress details")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for cmd in TOP:
        _add(sub, cmd, words)
    for name, (help_text, cmds) in GROUPS.items():
        group = sub.add_parser(name, help=help_text, description=help_text[:1].upper() + help_text[1:] + ".")
        inner = group.add_subparsers(dest=f"{name}_command", required=True, metavar="COMMAND")
        for cmd in cmds:
            _add(inner, cmd, words)
    return parser


BLAS_THREADS = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS")


def one_blas_thread(environ=os.environ) -> None:
    """Give numpy's and scipy's OpenBLAS one thread in this command's processes (set before either is
    imported; spawned workers inherit it), unless the environment names a count. The heavy work already
    runs on thread pools of its own (onnxruntime, llvmpipe) or in `--jobs` processes, and OpenBLAS's
    threads busy-wait after every small product beside them: on 2 cores they cost the demo's
    generation 13 % and its evaluation 20–35 % of wall time, for the same bytes (docs/performance.md)."""
    if not any(environ.get(name) for name in BLAS_THREADS):
        environ["OPENBLAS_NUM_THREADS"] = "1"


def main(argv: list[str] | None = None) -> int:
    """Entry point of the console script."""
    one_blas_thread()
    argv = sys.argv[1:] if argv is None else [str(a) for a in argv]
    args = build_parser(argv).parse_args(argv)
    logging.basicConfig(level=logging.INFO if args.verbose else logging.WARNING,
                        format="%(levelname)s %(name)s: %(message)s")
    try:
        return args.func(args)
    except InputError as exc:
        print(f"topobench: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("topobench: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        if not _stdout_closed():
            raise  # another pipe broke: not ours to hide
        # The reader of stdout went away (`topobench recipes list | head`): stop quietly, and let
        # nothing more reach the closed pipe, not even at exit.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141


def _stdout_closed() -> bool:
    """Whether stdout is a pipe whose reader has gone (poll reports an error on its write end)."""
    import select

    try:
        poller = select.poll()
        poller.register(sys.stdout.fileno(), select.POLLOUT)
        return any(ev & (select.POLLERR | select.POLLHUP) for _, ev in poller.poll(0))
    except (OSError, ValueError, AttributeError):  # no real stdout (replaced, closed): not a closed pipe
        return False


if __name__ == "__main__":
    sys.exit(main())
