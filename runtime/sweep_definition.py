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

from bndsl import ir
from bndsl.runtime.execution import Task, task_seed
from bndsl.runtime.sweep_values import Parameter, SweepError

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
