"""What one sweep is: its parameters, trials and seed, the network and world, and the tasks.

The definition is what every worker receives (with a task's setting index, trial and
seed), what ``results.json`` stores, and what ``--resume`` compares against.
"""

from __future__ import annotations

import dataclasses
import hashlib
import itertools
import json
import math
from dataclasses import dataclass
from typing import Any, Iterable

from bndsl import ir, rules
from bndsl.runtime.execution import Task, task_seed
from bndsl.runtime.sweep_values import Parameter, SweepError, format_value
from bndsl.settings import EBN_GAIN_LIMIT, MAX_PLAN_NODES, plan_nodes

MAX_TASKS = 10_000_000
METRICS = ("selections", "ticks", "achieved")


def apply_setting(network: ir.Network, parameters: Iterable[Parameter], values: Iterable[Any]) -> ir.Network:
    """``network`` with each parameter set to its value (the plan block is created with
    its defaults when the program has none and a plan setting is swept)."""
    changes: dict[str, dict[str, Any]] = {"params": {}, "plan": {}}
    for parameter, value in zip(parameters, values):
        if parameter.spec.kind == "score":
            value = None if value == "default" else value
        elif parameter.spec.kind == "number":
            value = float(value)
        changes[parameter.section][parameter.name] = value
    replaced = {}
    if changes["params"]:
        replaced["params"] = dataclasses.replace(network.params, **changes["params"])
    if changes["plan"]:
        replaced["plan"] = dataclasses.replace(network.plan or ir.Plan(), **changes["plan"])
    return dataclasses.replace(network, **replaced) if replaced else network


def check_rule_settings(network: ir.Network, parameters: Iterable[Parameter]) -> None:
    """SweepError for a setting the checker refuses under the network's rule (BN0601, and
    ebn's bound on γ and δ), or a swept rule of the other kind (`rules.check_override`):
    a swept setting is judged as it would be in the program's `params` block."""
    written = network.params.rule
    for parameter in parameters:
        if parameter.name != "rule":
            continue
        for value in parameter.values:
            try:
                rules.check_override(written, value)
            except ValueError as exc:
                raise SweepError(f"--param rule={value}: {exc}") from None
    ebn = rules.RULES["ebn"]
    for parameter in parameters:
        if parameter.section != "params":
            continue
        if rules.is_ebn(written) and parameter.name in ebn.unused_settings:
            raise SweepError(f"--param {parameter.name}: `{parameter.name}` has no meaning under `rule = ebn` "
                             f"(ebn's settings are {', '.join(ebn.own_settings)})")
        if not rules.is_ebn(written) and parameter.name in ebn.own_settings:
            raise SweepError(f"--param {parameter.name}: `{parameter.name}` is a setting of `rule = ebn` only, "
                             f"and `{network.name}` is written for `rule = {written}`")
        if rules.is_ebn(written) and parameter.name in ("gamma", "delta"):
            for value in parameter.values:
                if float(value) > EBN_GAIN_LIMIT:
                    raise SweepError(f"--param {parameter.name}={format_value(value)}: out of range, under "
                                     f"`rule = ebn` {parameter.name} must be at most {format_value(EBN_GAIN_LIMIT)}")


def check_tree_size(network: ir.Network, parameters: Iterable[Parameter]) -> None:
    """SweepError when a swept breadth and depth make a tree beyond `MAX_PLAN_NODES`, the
    checker's bound on a plan block (the largest of each is the largest tree)."""
    plan = network.plan or ir.Plan()
    largest = {"breadth": plan.breadth, "depth": plan.depth}
    for parameter in parameters:
        if parameter.section == "plan" and parameter.name in largest:
            largest[parameter.name] = max(parameter.values)
    nodes = plan_nodes(largest["breadth"], largest["depth"])
    if nodes > MAX_PLAN_NODES:
        raise SweepError(f"--param breadth={largest['breadth']} with depth={largest['depth']}: a search tree of "
                         f"{nodes:,} nodes; at most {MAX_PLAN_NODES:,}")


@dataclass(frozen=True)
class SweepDefinition:
    """Everything a task needs besides its own (setting, trial, seed); sent to workers."""

    program: str                       # the file as given on the command line
    program_sha256: str
    network: ir.Network
    world: str
    parameters: tuple[Parameter, ...]
    trials: int
    seed: int
    planning: bool = False
    max_ticks: int = 1000
    until: str | None = None
    world_options: tuple[tuple[str, str], ...] = ()
    metric: str = "selections"

    def __post_init__(self) -> None:
        names = [p.name for p in self.parameters]
        for name in names:
            if names.count(name) > 1:
                raise SweepError(f"--param {name} is given twice")
        if self.trials < 1:
            raise SweepError(f"--trials must be at least 1, got {self.trials}")
        if self.seed < 0:
            raise SweepError(f"--seed must be 0 or more, got {self.seed}")
        if self.metric not in METRICS:
            raise SweepError(f"--metric must be one of {', '.join(METRICS)}")
        check_rule_settings(self.network, self.parameters)
        check_tree_size(self.network, self.parameters)
        plan_settings = [p.name for p in self.parameters if p.section == "plan"]
        if plan_settings and not self.planning:
            raise SweepError(f"--param {plan_settings[0]} is a plan setting, but planning is off (add --plan)")
        if self.until is not None and self.until not in [b.name for b in self.network.behaviors]:
            raise SweepError(f"--until: no behavior `{self.until}` in `{self.network.name}`")
        if self.task_count > MAX_TASKS:
            raise SweepError(f"the sweep has {self.task_count} tasks (at most {MAX_TASKS})")

    @property
    def settings(self) -> list[tuple]:
        """Every combination of the parameters' values, the first parameter varying slowest."""
        return list(itertools.product(*(p.values for p in self.parameters)))

    def setting(self, index: int) -> tuple:
        """``settings[index]`` without building the list (a worker needs one setting)."""
        values = []
        for parameter in reversed(self.parameters):
            index, position = divmod(index, len(parameter.values))
            values.append(parameter.values[position])
        return tuple(reversed(values))

    @property
    def task_count(self) -> int:
        return math.prod(len(p.values) for p in self.parameters) * self.trials

    def trial_seed(self, trial: int) -> int:
        return task_seed(self.seed, trial)

    def as_json(self) -> dict[str, Any]:
        """The definition as stored in ``results.json`` and compared on ``--resume``."""
        return {
            "program": self.program,
            "program_sha256": self.program_sha256,
            "network": self.network.name,
            "world": self.world,
            "world_options": dict(self.world_options),
            "plan": self.planning,
            "max_ticks": self.max_ticks,
            "until": self.until,
            "trials": self.trials,
            "seed": self.seed,
            "metric": self.metric,
            "parameters": {p.name: list(p.values) for p in self.parameters},
        }

    @property
    def digest(self) -> str:
        text = json.dumps(self.as_json(), sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()[:16]

    def tasks(self) -> list[Task]:
        """One task per (setting, trial), in task order."""
        digest = self.digest
        seeds = [self.trial_seed(trial) for trial in range(self.trials)]
        return [
            Task(f"bn-sweep-{digest}-{index}-{trial}", (index, trial, seeds[trial]))
            for index in range(self.task_count // self.trials)
            for trial in range(self.trials)
        ]
