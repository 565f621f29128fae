"""Worlds: the hosts `bnc run` drives a network against, and the registry that names them.

A `World` is the real thing (as real as this project gets): each tick the run loop asks
it for an `Observation`, lets the network select, and hands it the outputs and the
selected behavior.  With `--plan` the loop also asks it for a `ForwardModel` to build the
behavior search tree with.  The run loop (`bndsl.cli.commands.run`) owns the network and its
goals; a world only reports when it ends a run by itself (`stop_reason`).

`WORLDS` maps a world's name to ``"module:factory"``; the module is imported only when
that world is used, so `bnc check` never pays for pymunk.  Registering a world is a
one-line edit here (TEAM.md).  A factory is called as ``factory(network, options)`` with
the checked `ir.Network` and the ``--world-option KEY=VALUE`` pairs of the command line,
and raises `ValueError` with a one-line message when the network or an option does not
fit the world.
"""

from __future__ import annotations

import importlib
from abc import ABC, abstractmethod
from typing import Any, Callable, Mapping

from bndsl import ir
from bndsl.runtime.forward_model import ForwardModel, Observation, Outputs

WORLDS: dict[str, str] = {
    "symbolic": "bndsl.runtime.worlds.symbolic:SymbolicWorld",
    "khepera": "bndsl.runtime.worlds.khepera_host:create",
}


class World(ABC):
    """One environment a network runs in, one tick at a time."""

    static: bool = False
    """True when nothing but the selected behavior changes the world (a symbolic world):
    then a tick with nothing executable repeats forever and the run loop stops there."""

    @abstractmethod
    def reset(self, seed: int) -> None:
        """Start a new run; the same seed gives the same run."""

    @abstractmethod
    def observe(self) -> Observation:
        """What the network reads this tick."""

    @abstractmethod
    def act(self, outputs: Outputs, selected: int | None) -> None:
        """Advance one tick with the network's ``outputs`` (defaults plus the selected
        behavior's `do` block) and ``selected`` (behavior index, or None when the tick
        selected nothing)."""

    def stop_reason(self) -> str | None:
        """Why the world ends the run by itself (e.g. ``"battery_empty"``), else None."""
        return None

    @abstractmethod
    def forward_model(self) -> ForwardModel:
        """A forward model whose `initial` state is this world's current state."""

    def summary(self) -> dict[str, Any]:
        """Extra keys for `bnc run --json` (e.g. distance travelled); JSON-ready values."""
        return {}


WorldFactory = Callable[[ir.Network, Mapping[str, str]], World]


def world_factory(name: str) -> WorldFactory:
    """The factory registered as ``name``; `KeyError` for an unknown world."""
    module_name, _, attribute = WORLDS[name].partition(":")
    return getattr(importlib.import_module(module_name), attribute)


def create_world(name: str, network: ir.Network, options: Mapping[str, str] | None = None) -> World:
    """A new world ``name`` for ``network``; see the module docstring for errors."""
    return world_factory(name)(network, dict(options or {}))
