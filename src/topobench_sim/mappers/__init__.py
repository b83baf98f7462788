"""Mappers (DESIGN §4): the six baselines and plug-ins from the entry-point group `topobench_sim.mappers`."""

from __future__ import annotations

from importlib import metadata
from typing import Callable

from topobench_sim.errors import InputError
from topobench_sim.mappers.base import CaseView, Mapper, MapperOutput, chain_graph_for, default_taus
from topobench_sim.mappers.fabmap import FabMap
from topobench_sim.mappers.learned import BeliefUpdate, GreedyMatching, SequenceMatching
from topobench_sim.mappers.ratslam import RatSLAM

ENTRY_POINT_GROUP = "topobench_sim.mappers"
BUILTINS: dict[str, Callable[..., Mapper]] = {
    "gm": GreedyMatching,
    "sm-med": lambda **kw: SequenceMatching(rule="median", name="sm-med", **kw),
    "sm-all": lambda **kw: SequenceMatching(rule="all", name="sm-all", **kw),
    "pbu": BeliefUpdate,
    "fabmap": FabMap,
    "ratslam": RatSLAM,
}


def available() -> dict[str, Callable[..., Mapper]]:
    """Built-in mappers and plug-ins (a plug-in's entry point is a callable returning a Mapper)."""
    found = dict(BUILTINS)
    for ep in metadata.entry_points(group=ENTRY_POINT_GROUP):
        found[ep.name] = lambda ep=ep, **kw: ep.load()(**kw)
    return found


def get_mapper(name: str, **params) -> Mapper:
    """A mapper by name with its parameters (unknown parameters are errors)."""
    makers = available()
    if name not in makers:
        raise InputError(name, "unknown mapper", f"use one of {', '.join(makers)}")
    try:
        return makers[name](**params)
    except TypeError as exc:
        raise InputError(name, f"bad parameters: {exc}", "see docs/baselines.md") from None


__all__ = ["BeliefUpdate", "CaseView", "FabMap", "GreedyMatching", "Mapper", "MapperOutput", "RatSLAM",
           "SequenceMatching", "available", "chain_graph_for", "default_taus", "get_mapper"]
