"""Symbolic worlds: a network run against its own add and delete lists.

The world is nothing but the count of every state proposition (`sensor NAME` without
an expression), starting from the program's `init` block.  Selecting a behavior applies
its effects through the interpreter (`Interpreter.apply_effects`: add increments, delete
decrements, true while positive), so the world and the network agree on the meaning of
a proposition by construction.  Under rule ebn every behavior of the tick's running set
acts (`Interpreter.apply_running`: all their deletes, then all their adds).  The same
counts are the states of the symbolic forward model and of the breadth-first baselines:
`shortest_plan`, the optimum the planner is measured against (one behavior a step), and
under rule ebn `shortest_concurrent_plan`, the fewest ticks when a tick may run any set of
executable behaviors whose resources fit together.
"""

from __future__ import annotations

from collections import deque

import numpy as np
from typing import Any, Callable, Hashable, Mapping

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
        breadth-first search; None for both keys when there is none, and besides them
        ``optimum_unknown``, the reason, when the search reached its bound), and under rule
        ebn the concurrent optimum beside it (`concurrent_optimum`)."""
        names = [b.name for b in self.network.behaviors]
        try:
            best = shortest_plan(self.interpreter, tuple(self.network.init))
        except SearchBoundExceeded as exc:
            found = {"optimum": None, "optimal_sequence": None, "optimum_unknown": str(exc)}
        else:
            found = {"optimum": None if best is None else len(best),
                     "optimal_sequence": None if best is None else [names[b] for b in best]}
        if self.interpreter.ebn is not None:
            found |= concurrent_optimum(self.interpreter, tuple(self.network.init))
        return found


CONCURRENT_STATES = 50_000
"""Most distinct states the concurrent search stores (as `shortest_plan`)."""
CONCURRENT_STEPS = 1_000_000
"""Most steps of work the concurrent search takes: a step is one behavior looked at while
enumerating a state's running sets, one behavior's effects applied, or one behavior's
executability in a state reached (a state costs as many steps as the network has
behaviors).  A state with E executable behaviors on free resources has up to 2^E − 1
sets, so states alone bound nothing; at a few µs a step the bound is a few seconds."""


class SearchBoundExceeded(Exception):
    """A breadth-first search stopped at its bound before it could say whether, or in how
    many steps, the goals can be reached; the message says which bound."""


def concurrent_optimum(interpreter: Interpreter, counts: Counts) -> dict[str, Any]:
    """``concurrent_optimum`` (ticks) and ``concurrent_optimal_sequence`` (each tick's set
    of names, in declaration order), None when no sequence of sets exists; both None and
    ``concurrent_optimum_unknown`` the reason when the search reached its bound."""
    names = interpreter.behavior_names
    try:
        best = shortest_concurrent_plan(interpreter, counts)
    except SearchBoundExceeded as exc:
        return {"concurrent_optimum": None, "concurrent_optimal_sequence": None,
                "concurrent_optimum_unknown": str(exc)}
    return {"concurrent_optimum": None if best is None else len(best),
            "concurrent_optimal_sequence": None if best is None else [[names[b] for b in step] for step in best]}


def running_sets(executable: list[int], uses: list[tuple[tuple[int, int], ...]], units: list[int],
                 concurrent: bool = True, spend: Callable[[int], None] = lambda steps: None):
    """Every non-empty set of the ``executable`` behaviors (ascending) whose resource units
    fit together (``uses[k]``: behavior k's (resource, units); ``units``: each resource's),
    as ascending tuples; without ``concurrent`` the single behaviors.  Larger sets of
    earlier behaviors come first: a depth-first walk that takes each behavior that fits
    before leaving it out, kept iterative (a network may have thousands of behaviors) and
    charging ``spend`` one step per behavior it looks at."""
    if not concurrent:
        for k in executable:
            spend(1)
            yield (k,)
        return
    free = list(units)
    chosen: list[int] = []
    taken: list[bool] = []              # taken[i]: executable[i] is in the set
    while True:
        while len(taken) < len(executable):
            spend(1)
            k = executable[len(taken)]
            fits = all(free[r] >= n for r, n in uses[k])
            if fits:
                for r, n in uses[k]:
                    free[r] -= n
                chosen.append(k)
            taken.append(fits)
        if chosen:
            yield tuple(chosen)
        while taken and not taken[-1]:  # back to the last behavior taken, and leave it out
            taken.pop()
        if not taken:
            return
        taken[-1] = False
        for r, n in uses[chosen.pop()]:
            free[r] += n


def steps_to(parents: dict, state: Counts) -> tuple:
    """The steps from a breadth-first search's start to ``state``, read back through
    ``parents`` (state -> (previous state, step), None at the start)."""
    steps = []
    step = parents[state]
    while step is not None:
        state, taken = step
        steps.append(taken)
        step = parents[state]
    return tuple(reversed(steps))


def shortest_plan(interpreter: Interpreter, counts: Counts, max_states: int = 50_000) -> tuple[int, ...] | None:
    """The shortest behavior sequence from ``counts`` that achieves every goal, by
    breadth-first search over symbolic states (behaviors tried in declaration order, so
    the first shortest sequence found is also the lexicographically smallest by index).

    None when no sequence exists (the reachable states are exhausted); raises
    `SearchBoundExceeded` when ``max_states`` distinct states are stored without an answer
    (counts can grow without bound, so the space need not be finite, and "no plan" would
    then be a guess).  The empty sequence when the goals already hold; None too for a
    network without goals or with inputs (a symbolic state does not determine its sensors).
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
            return steps_to(parents, state)
        for behavior in np.flatnonzero(interpreter.executable(truths)).tolist():
            successor = tuple(interpreter.apply_effects(state, behavior).tolist())
            if successor not in parents:
                if len(parents) >= max_states:
                    raise SearchBoundExceeded(
                        f"not computed: the breadth-first search reached its bound of {max_states:,} states "
                        f"({len(steps_to(parents, state)):,} behaviors deep) without reaching the goals")
                parents[successor] = (state, behavior)
                queue.append(successor)
    return None


def shortest_concurrent_plan(interpreter: Interpreter, counts: Counts, max_states: int | None = None,
                             max_steps: int | None = None) -> tuple[tuple[int, ...], ...] | None:
    """The fewest ticks from ``counts`` to every goal when a tick may run any set of the
    behaviors executable there whose resources fit together (`running_sets`), the set
    acting as a tick's running set does (`Interpreter.apply_running`: every delete, then
    every add): exact breadth-first search over states, a state's sets in `running_sets`
    order, so the first shortest sequence found is returned.  A goal is tested when its
    state is first reached, which ends the search one level early.

    None when the goals cannot be reached (the reachable states are exhausted), and, as
    `shortest_plan`, for a network without goals or with inputs; the empty sequence when
    the goals already hold.  Raises `SearchBoundExceeded` once ``max_states`` distinct
    states are stored or ``max_steps`` steps taken without an answer (None: the module's
    `CONCURRENT_STATES` and `CONCURRENT_STEPS`).
    """
    max_states = CONCURRENT_STATES if max_states is None else max_states
    max_steps = CONCURRENT_STEPS if max_steps is None else max_steps
    network = interpreter.network
    if not network.goals or network.inputs:
        return None
    uses = [b.uses for b in network.behaviors]
    units = [r.units for r in network.resources]
    concurrent = network.params.concurrent

    def evaluate(state: Counts) -> tuple[bool, list[int]]:
        spend(len(uses))
        truths, goals = interpreter.evaluate((), np.array(state, dtype=np.int64))
        return not goals.any(), np.flatnonzero(interpreter.executable(truths)).tolist()

    def stop(bound: str) -> SearchBoundExceeded:
        return SearchBoundExceeded(
            f"not computed: the breadth-first search over running sets reached its bound of {bound} "
            f"({len(parents):,} states, {applied:,} sets applied, {len(steps_to(parents, state)):,} ticks deep) "
            f"without reaching the goals")

    def spend(steps: int) -> None:
        nonlocal work
        work += steps
        if work > max_steps:
            raise stop(f"{max_steps:,} steps")

    start = state = tuple(counts)
    parents: dict[Counts, tuple[Counts, tuple[int, ...]] | None] = {start: None}
    work = applied = 0
    achieved, executable = evaluate(start)
    if achieved:
        return ()
    queue: deque[tuple[Counts, list[int]]] = deque([(start, executable)])
    while queue:
        state, executable = queue.popleft()
        for running in running_sets(executable, uses, units, concurrent, spend):
            spend(len(running))
            applied += 1
            successor = tuple(interpreter.apply_running(state, running).tolist())
            if successor in parents:
                continue
            if len(parents) >= max_states:
                raise stop(f"{max_states:,} states")
            parents[successor] = (state, running)
            achieved, following = evaluate(successor)
            if achieved:
                return steps_to(parents, successor)
            queue.append((successor, following))
    return None
