"""The `topobench` subcommands: one module each (`vpr` and `world` are packages of them), in `--help`
order. A command module has NAME, HELP, EXAMPLES (and optionally DESCRIPTION and PARENTS: parent
parsers from `common`), `add_arguments(parser)`, and `run(args) -> int`, which calls one library
function and prints."""

from topobench_sim.commands import (embed, evaluate, generate, imports, inspect, mine, report, score, sheet, stats,
                                    transfer, verify)
from topobench_sim.commands.assets import install as assets_install
from topobench_sim.commands.assets import list as assets_list
from topobench_sim.commands.recipes import copy as recipes_copy
from topobench_sim.commands.recipes import list as recipes_list
from topobench_sim.commands.vpr import agreement, export, vocabulary, whiten
from topobench_sim.commands.vpr import list as vpr_list
from topobench_sim.commands.world import build, preview, render
from topobench_sim.commands import assets, recipes, vpr, world

TOP = (score, embed, sheet, generate, verify, imports, mine, stats, evaluate, inspect, report, transfer)
GROUPS = {"assets": (assets.HELP, (assets_install, assets_list)), "recipes": (recipes.HELP, (recipes_list, recipes_copy)), "vpr": (vpr.HELP, (vpr_list, vocabulary, whiten, export, agreement)),
          "world": (world.HELP, (build, render, preview))}
