"""One episode of a sweep: a closed-loop run of the network, with a task's setting applied.

The worker side of `bnc sweep` (`run_task`) and the unit `bnc experiment` shares
(`run_episode`); the loop itself is `runtime.runner.run`, the one `bnc run` uses.
"""

from __future__ import annotations

from typing import Any

from bndsl import ir
from bndsl.runtime.sweep_definition import SweepDefinition, apply_setting


def run_episode(network: ir.Network, world_name: str, seed: int, *, plan: bool = False, max_ticks: int = 1000,
                until: str | None = None, world_options: dict[str, str] | None = None) -> dict[str, Any]:
    """One closed-loop run of ``network`` in a fresh ``world_name`` world seeded ``seed``.

    Returns the run record's JSON (`RunRecord.as_json`, what `bnc run --json` reports).
    With ``plan`` the network's plan block (its defaults if it has none) drives the
    planner.  This is the unit `bnc sweep` and `bnc experiment` run as tasks; the loop
    itself is `runtime.runner.run`, the one `bnc run` uses.
    """
    from bndsl.runtime.runner import run
    from bndsl.runtime.worlds import create_world

    world = create_world(world_name, network, world_options or {})
    until_index = None if until is None else network.behavior_index(until)
    record = run(network, world, plan=network.plan or ir.Plan(), planning=plan, seed=seed,
                 max_ticks=max_ticks, until=until_index)
    return record.as_json()


def run_task(definition: SweepDefinition, setting_index: int, trial: int, seed: int) -> dict[str, Any]:
    """The worker side of one task: the episode's measures (no setting, no timing, so the
    result depends on the arguments alone)."""
    network = apply_setting(definition.network, definition.parameters, definition.setting(setting_index))
    summary = run_episode(network, definition.world, seed, plan=definition.planning,
                          max_ticks=definition.max_ticks, until=definition.until,
                          world_options=dict(definition.world_options))
    return {key: summary[key] for key in ("achieved", "ticks", "selections", "stop")}
