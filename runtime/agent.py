"""The embedding API: an `Agent` is a network plus its running state.

A host (a robot loop, a game, a test) loads a `.bn` file once and calls `Agent.step`
with a dict of inputs each tick; it gets back which behavior to run and its outputs.
Everything is by name, so the host never sees indices; `AgentStep.result` keeps the
full `TickResult` for hosts that want arrays.

    from bndsl.runtime import Agent
    agent = Agent("examples/khepera.bn")
    step = agent.step({"ir": [0.0] * 8, "light": [480.0] * 8, "battery": 300.0,
                       "light_dist": 900.0, "in_area": False})
    print(step.selected, step.outputs["left"], step.activation["go_straight"])
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

from bndsl import ir
from bndsl.runtime.interpreter import Interpreter, State, TickResult


@dataclass(frozen=True)
class AgentStep:
    """One tick as a host reads it: names instead of indices."""

    tick: int
    selected: str | None
    activation: dict[str, float]
    executable: tuple[str, ...]
    outputs: dict[str, float | bool]
    goals: dict[str, float]
    theta: float
    rounds: int
    result: TickResult


class Agent:
    """A behavior network with its state: ``Agent(path_or_network, rule=None, engine=None,
    backend="py", real=None)`` (``backend="c"`` runs its ticks in the compiled network;
    ``real="float"`` in single precision, `bndsl.reals`)."""

    def __init__(self, network: ir.Network | str | Path, rule: str | None = None, engine: str | None = None,
                 backend: str = "py", real: str | None = None):
        if not isinstance(network, ir.Network):
            from bndsl import frontend

            network = frontend.load(network)
        self.network = network
        self.interpreter = Interpreter(network, rule, engine=engine, backend=backend, real=real)
        self.state: State = self.interpreter.initial_state()

    @classmethod
    def from_source(cls, source: str, filename: str = "<input>", rule: str | None = None) -> "Agent":
        """An agent for `.bn` source text (raises `bndsl.CheckFailed` when it does not check)."""
        from bndsl import frontend

        return cls(frontend.loads(source, filename), rule)

    def reset(self) -> None:
        """Back to the initial state (activations 0, θ initial, `init` counts)."""
        self.state = self.interpreter.initial_state()

    def step(self, inputs: Mapping[str, Any], forced: str | None = None) -> AgentStep:
        """Run one tick on ``inputs`` (input name -> float, bool or list; a state
        proposition's name sets its count).  ``forced`` runs that behavior instead of the
        network's winner (it must be executable)."""
        it = self.interpreter
        result = it.tick(self.state, inputs, forced)
        names = it.behavior_names
        return AgentStep(
            tick=result.tick,
            selected=None if result.selected is None else names[result.selected],
            activation=dict(zip(names, result.activation.tolist())),
            executable=tuple(names[i] for i in result.executable.nonzero()[0].tolist()),
            outputs=result.outputs,
            goals=dict(zip(it.goal_names, result.goals.tolist())),
            theta=result.theta,
            rounds=result.rounds,
            result=result,
        )
