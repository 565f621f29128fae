"""Symbolic worlds: a network run against its own add and delete lists.

The world is nothing but the count of every state proposition (`sensor NAME` without
an expression), starting from the program's `init` block.  Selecting a behavior applies
its effects through the interpreter (`Interpreter.apply_effects`: add increments, delete
decrements, true while positive), so the world and the network agree on the meaning of
a proposition by construction.  Under rule ebn every behavior of the tick's running set
acts (`Interpreter.apply_running`: all their deletes, then all their adds).  The same counts are the states of the symbolic forward
model and of the breadth-first baseline `shortest_plan`, which gives the optimum the
planner is measured against.
"""

from __future__ import annotations

from collections import deque

import numpy as np
from typing import Any, Hashable, Mapping

from bndsl import ir
from bndsl.runtime.forward_model import Controller, ForwardModel, Observation, Outputs
from bndsl.runtime.interpreter import Interpreter
from bndsl.runtime.strips import StripsProblem
from bndsl.runtime.worlds import World

Counts = tuple[int, ...]


class SymbolicModel(ForwardModel):
    """The symbolic forward model: a state is a counts tuple, a behavior its effects.

    ``inputs``, when given, are held fixed in every predicted state (`bnc plan --inputs`
    on a network with computed sensors): the model predicts no *change* of inputs, so
    it does not claim to predict them and the leaves are scored by goals and activation.
    """

    predicts_inputs = False

    def __init__(self, interpreter: Interpreter, counts: Counts, inputs: Mapping[str, Any] | None = None):
        self.interpreter = interpreter
        self.counts = tuple(counts)
        self.inputs = dict(inputs or {})

    def initial(self) -> Counts:
        return self.counts

    def predict(self, state: Counts, behavior: int, controller: Controller) -> Counts:
        return tuple(self.interpreter.apply_effects(state, behavior).tolist())

    def predict_running(self, state: Counts, running: tuple[int, ...], controller: Controller) -> Counts:
        return tuple(self.interpreter.apply_running(state, running).tolist())

    def observe(self, state: Counts) -> Observation:
        return Observation(self.inputs, state)

    def key(self, state: Counts) -> Hashable:
        return state


class StripsModel(ForwardModel):
    """The symbolic model of a STRIPS network (`runtime.strips`): a state is the bitset of
    true propositions.  It predicts exactly what `SymbolicModel` predicts (its observation
    holds the same 0/1 counts), and ``strips`` lets the best-first search read states
    without observing them."""

    predicts_inputs = False

    def __init__(self, strips: StripsProblem, counts: Counts):
        self.strips = strips
        self.start = strips.bits(counts)

    def initial(self) -> int:
        return self.start

    def predict(self, state: int, behavior: int, controller: Controller | None) -> int:
        return self.strips.successor(state, behavior)

    def predict_running(self, state: int, running: tuple[int, ...], controller: Controller | None) -> int:
        """Every delete of the set, then every add (`Interpreter.apply_running`)."""
        deleted = added = 0
        for behavior in running:
            deleted |= self.strips.delete[behavior]
            added |= self.strips.add[behavior]
        return (state & ~deleted) | added

    def observe(self, state: int) -> Observation:
        return Observation({}, self.strips.counts(state))

    def key(self, state: int) -> Hashable:
        return state


def symbolic_model(interpreter: Interpreter, counts: Counts, inputs: Mapping[str, Any] | None = None,
                   strips: StripsProblem | None = None) -> SymbolicModel | StripsModel:
    """The forward model of a symbolic world in ``counts``: the bitset model when the
    network is a STRIPS problem (``strips``, if already derived) and no count exceeds 1,
    else the counting model."""
    if not inputs and all(c <= 1 for c in counts):
        strips = strips or StripsProblem.of(interpreter.network)
        if strips is not None:
            return StripsModel(strips, counts)
    return SymbolicModel(interpreter, counts, inputs)


class SymbolicWorld(World):
    """`bnc run --world symbolic`: the counts, changed by the effects of the behaviors
    that ran (the selected one; under rule ebn the tick's running set).

    Nothing else changes the world, so a tick where nothing is executable will repeat
    forever: `static` tells the run loop it may stop there.
    """

    static = True
    inputs: Mapping[str, str] = {}
    """None: every proposition of a symbolic network is a state proposition."""

    def __init__(self, network: ir.Network):
        self.network = network
        self.interpreter = Interpreter(network)
        self.counts: Counts = tuple(network.init)
        self.strips = StripsProblem.of(network)

    def reset(self, seed: int) -> None:
        self.counts = tuple(self.network.init)

    def observe(self) -> Observation:
        return Observation({}, self.counts)

    def act(self, outputs: Outputs, selected: int | None, running: tuple[int, ...] = ()) -> None:
        if running:
            self.counts = tuple(self.interpreter.apply_running(self.counts, running).tolist())
        elif selected is not None:
            self.counts = tuple(self.interpreter.apply_effects(self.counts, selected).tolist())

    def forward_model(self) -> SymbolicModel | StripsModel:
        return symbolic_model(self.interpreter, self.counts, strips=self.strips)

    def summary(self) -> dict:
        true = [s.name for s, c in zip(self.network.sensors, self.counts) if s.is_state and c > 0]
        return {"true": true}

    def optimum(self) -> dict[str, Any]:
        """The shortest behavior sequence from `init` that achieves every goal (by
        breadth-first search; None for both keys when there is none)."""
        best = shortest_plan(self.interpreter, tuple(self.network.init))
        return {"optimum": None if best is None else len(best),
                "optimal_sequence": None if best is None else [self.network.behaviors[b].name for b in best]}


def shortest_plan(interpreter: Interpreter, counts: Counts, max_states: int = 50_000) -> tuple[int, ...] | None:
    """The shortest behavior sequence from ``counts`` that achieves every goal, by
    breadth-first search over symbolic states (behaviors tried in declaration order, so
    the first shortest sequence found is also the lexicographically smallest by index).

    None when no sequence exists among the first ``max_states`` distinct states (counts
    can grow without bound, so the space need not be finite).  The empty sequence when
    the goals already hold; None too for a network without goals
    or with inputs (a symbolic state does not determine its sensors).
    """
    network = interpreter.network
    if not network.goals or network.inputs:
        return None
    start = tuple(counts)
    parents: dict[Counts, tuple[Counts, int] | None] = {start: None}
    queue: deque[Counts] = deque([start])
    while queue:
        state = queue.popleft()
        truths, goals = interpreter.evaluate((), np.array(state, dtype=np.int64))
        if not goals.any():
            sequence: list[int] = []
            step = parents[state]
            while step is not None:
                state, behavior = step
                sequence.append(behavior)
                step = parents[state]
            return tuple(reversed(sequence))
        for behavior in np.flatnonzero(interpreter.executable(truths)).tolist():
            successor = tuple(interpreter.apply_effects(state, behavior).tolist())
            if successor not in parents:
                if len(parents) >= max_states:
                    return None
                parents[successor] = (state, behavior)
                queue.append(successor)
    return None
