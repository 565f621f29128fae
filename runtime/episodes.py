"""One episode: a fresh world, the run loop, and its record -- the unit that `bnc sweep` and
`bnc experiment` run as tasks (`bnc run` is the same loop on a world it built itself).

The result depends on the arguments alone (the world's seed included), which is what makes
sweeps and experiments give identical files for any number of workers.
"""

from __future__ import annotations

from typing import Callable

from bndsl import ir
from bndsl.runtime.interpreter import TickResult


def run_episode(network: ir.Network, world_name: str, seed: int, *, plan: bool = False, max_ticks: int = 1000,
                until: str | None = None, world_options: dict[str, str] | None = None,
                watch: Callable[[object], Callable[[TickResult], None] | None] | None = None):
    """``(record, world)``: one closed-loop run of ``network`` in a fresh ``world_name``
    world (`create_world`) seeded ``seed``, until the goals hold, ``until`` is selected,
    ``max_ticks`` pass or the world ends it.  With ``plan`` the network's plan block (its
    defaults if it has none) drives the planner.  ``watch``, given the world before the run,
    returns the loop's ``on_tick`` (figures of the first trials)."""
    from bndsl.runtime.interpreter import Interpreter
    from bndsl.runtime.runner import run
    from bndsl.runtime.worlds import create_world

    world = create_world(world_name, network, world_options or {})
    record = run(network, world, interpreter=Interpreter(network), plan=network.plan or ir.Plan(), planning=plan,
                 seed=seed, max_ticks=max_ticks, until=None if until is None else network.behavior_index(until),
                 on_tick=watch(world) if watch is not None else None)
    return record, world
