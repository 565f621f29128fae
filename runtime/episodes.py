"""One episode: a fresh world, the run loop, and its record -- the unit that `bnc sweep` and
`bnc experiment` run as tasks (`bnc run` is the same loop on a world it built itself).

The result depends on the arguments alone (the world's seed included), which is what makes
sweeps and experiments give identical files for any number of workers.
"""

from __future__ import annotations

from typing import Any, Callable, Protocol

from bndsl import ir
from bndsl.runtime.interpreter import Interpreter, TickResult
from bndsl.runtime.planner import SearchTree


class Watcher(Protocol):
    """What watches an episode: the run loop's two callbacks, as `trace_run.RunTrace`
    has them (so an episode's trace is written as `bnc run --trace` writes it)."""

    def on_tick(self, result: TickResult) -> None: ...

    def on_tree(self, tree: SearchTree) -> None: ...


Watch = Callable[[Any, Interpreter, "ir.Plan | None"], "Watcher | None"]
"""Given the episode's world (before the run), its interpreter and, when it plans, its plan
settings (None otherwise), returns the episode's `Watcher` or None."""


def run_episode(network: ir.Network, world_name: str, seed: int, *, plan: bool = False, max_ticks: int = 1000,
                until: str | None = None, world_options: dict[str, str] | None = None,
                watch: Watch | None = None, real: str | None = None):
    """``(record, world)``: one closed-loop run of ``network`` in a fresh ``world_name``
    world (`create_world`) seeded ``seed``, until the goals hold, ``until`` is selected,
    ``max_ticks`` pass or the world ends it.  With ``plan`` the network's plan block (its
    defaults if it has none) drives the planner.  ``watch`` sees every tick and every
    search tree (the figures and traces of the first trials); ``real`` is the
    interpreter's precision (None: double)."""
    from bndsl.runtime.runner import run
    from bndsl.runtime.worlds import create_world

    world = create_world(world_name, network, world_options or {})
    interpreter = Interpreter(network, real=real)
    settings = network.plan or ir.Plan()
    watcher = watch(world, interpreter, settings if plan else None) if watch is not None else None
    record = run(network, world, interpreter=interpreter, plan=settings, planning=plan, seed=seed,
                 max_ticks=max_ticks, until=None if until is None else network.behavior_index(until),
                 on_tick=watcher.on_tick if watcher is not None else None,
                 on_tree=watcher.on_tree if watcher is not None and plan else None)
    return record, world
