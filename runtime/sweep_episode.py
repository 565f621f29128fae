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
    planner.  The episode itself is `runtime.episodes.run_episode`, which `bnc experiment`
    runs too.
    """
    from bndsl.runtime.episodes import run_episode as episode

    record, _ = episode(network, world_name, seed, plan=plan, max_ticks=max_ticks, until=until,
                        world_options=world_options)
    return record.as_json()


def run_task(definition: SweepDefinition, setting_index: int, trial: int, seed: int) -> dict[str, Any]:
    """The worker side of one task: the episode's measures (no setting, no timing, so the
    result depends on the arguments alone)."""
    network = apply_setting(definition.network, definition.parameters, definition.setting(setting_index))
    summary = run_episode(network, definition.world, seed, plan=definition.planning,
                          max_ticks=definition.max_ticks, until=definition.until,
                          world_options=dict(definition.world_options))
    return {key: summary[key] for key in ("achieved", "ticks", "selections", "stop")}
