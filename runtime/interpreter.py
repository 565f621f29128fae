"""The spreading-activation interpreter: one `Interpreter` per network, many `State`s.

Shape, and why:

- Rule ebn (spec/semantics.md section 14) has a tick of its own: its backend
  (`runtime.ebn.EbnEngine`) also owns that rule's states and commits.
- `Interpreter` is built once from an `ir.Network` and is stateless afterwards, so one
  interpreter serves the real run, the planner's tree nodes and the tests at once.  What
  computes a tick is its *backend* (`runtime.tick_backend`: the Python one, or the network
  compiled to C), composed in; the interpreter keeps what every backend shares: checking
  and converting inputs, states, committing a selection, effects.
- `State` is everything that carries from one tick to the next (activation vector, θ,
  state-proposition counts, tick counter); it is small and `copy()` is cheap, because the
  planner holds one per tree node.
- A tick is two pieces with one source of truth: `spread` (evaluate the inputs, run the
  spreading rounds and the threshold loop; pure, the state is not touched) and `commit`
  (select a behavior -- the network's own winner or a forced one -- reset it, restore θ,
  compute the outputs; this writes the state).  `tick` is exactly ``commit(spread())``.
  The planner expands a node with one `spread` and derives every child with `successor`.

The normative rules are in `spec/semantics.md`; `runtime.spreading` holds the Δ terms.
"""

from __future__ import annotations

import operator
from typing import Any, Callable, Iterable, Iterator, Mapping, Sequence

import numpy as np

from bndsl import ir, reals, rules
from bndsl.runtime.inputs import FLOAT_ONLY, InputValueError, convert_count, convert_value
from bndsl.runtime.spreading import Topology
from bndsl.runtime.tick import Spread, State, TickResult
from bndsl.runtime.tick_backend import TickBackend, open_backend

__all__ = ["Interpreter", "InputValueError", "Spread", "State", "TickResult"]


class Interpreter:
    """Runs one network's ticks; see the module docstring for the shape."""

    def __init__(self, network: ir.Network, rule: str | None = None, engine: str | None = None,
                 backend: str = "py", real: str | None = None):
        """``backend``: ``"py"`` or ``"c"`` (`tick_backend.TICK_BACKENDS`); ``engine`` one
        of its variants (`backends.ENGINES`: ``numpy``/``compiled`` for py,
        ``general``/``unrolled`` for c), whatever the network's size; None lets the backend
        choose by size.  ``real``: the precision of every real value, ``"double"`` (None)
        or ``"float"`` (`bndsl.reals`; float32 states, inputs rounded to float).
        ValueError for an engine the backend does not have or that cannot run ``real``."""
        self.real = real = reals.check(real)
        self._float = real == reals.FLOAT
        self.dtype = np.float32 if self._float else np.float64
        self._theta = self.dtype(reals.rounding(real)(network.params.theta)) if self._float \
            else float(network.params.theta)
        self.network = network
        self.params = params = network.params
        self.rule = rules.get(rule or params.rule).name
        rules.check_override(params.rule, rule)
        if params.max_rounds < 1:
            raise ValueError("max_rounds must be at least 1")
        if not params.gamma > 0:
            raise ValueError("gamma must be positive: the internal links are scaled by phi/gamma and delta/gamma")
        self.topology = None if rules.is_ebn(self.rule) else Topology(network, self.rule, real)
        self.behavior_names = tuple(b.name for b in network.behaviors)
        self.sensor_names = tuple(s.name for s in network.sensors)
        self.goal_names = tuple(g.name for g in network.goals)
        self.input_names = tuple(i.name for i in network.inputs)
        self.output_names = tuple(o.name for o in network.outputs)
        self._behavior_index = {name: i for i, name in enumerate(self.behavior_names)}
        self._state_sensor_index = {s.name: i for i, s in enumerate(network.sensors) if s.is_state}
        self._input_specs = tuple((i.name, i.type.base, i.type.size) for i in network.inputs)
        self._input_set = frozenset(self.input_names)
        self._pick_inputs = _picker(self.input_names)
        self._init_counts = np.array(list(network.init) or [0] * len(network.sensors), dtype=np.int64)
        if len(self._init_counts) != len(network.sensors):
            raise ValueError("network.init must give one count per sensor")
        add = [np.array(sorted(set(b.add_sensors)), dtype=np.intp) for b in network.behaviors]
        delete = [np.array(sorted(set(b.del_sensors)), dtype=np.intp) for b in network.behaviors]
        self._effects = list(zip(add, delete))
        self._strips = network.params.state == "strips"
        self.backend: TickBackend = open_backend(backend, network, self.rule, self.topology, engine, real)
        self.engine = self.backend.engine
        self.ebn = self.backend if rules.is_ebn(self.rule) else None
        """Rule ebn's engine (`runtime.ebn.EbnEngine`), which also owns that rule's states
        and commits (running sets, resource thresholds); None under the other rules."""
        if self.ebn is not None:
            self.resource_names = self.ebn.resource_names

    # --- states and inputs ----------------------------------------------------------------

    def initial_state(self) -> State:
        """All activations zero, θ at its initial value, counts from the program's `init`."""
        if self.ebn is not None:
            return self.ebn.initial_state()
        return State(np.zeros(len(self.behavior_names), dtype=self.dtype), self._theta, self._init_counts.copy(), 0)

    def index(self, behavior: int | str) -> int:
        """A behavior's index from its name or index."""
        if isinstance(behavior, str):
            try:
                return self._behavior_index[behavior]
            except KeyError:
                raise ValueError(f"unknown behavior `{behavior}`") from None
        index = int(behavior)
        if not 0 <= index < len(self.behavior_names):
            raise ValueError(f"behavior index {index} out of range")
        return index

    def convert_inputs(self, inputs: Mapping[str, Any]) -> tuple[tuple, dict[int, int]]:
        """Check ``inputs`` against the declared inputs and convert them.

        Returns the input values in declaration order (float / bool, tuples for arrays) and
        the state-proposition counts the mapping sets: a key naming a state proposition
        sets its count (``true`` -> 1, ``false`` -> 0, a non-negative integer -> that
        count).  Raises `InputValueError` for a missing or unknown name, a wrong type or
        a wrong array length.
        """
        values = []
        for name, base, size in self._input_specs:
            try:
                value = inputs[name]
            except KeyError:
                raise InputValueError(f"missing input `{name}`") from None
            kind = type(value)    # the common, already-right cases first: no call, no copy
            if size is None:
                if kind is float if base == ir.REAL else kind is bool:
                    values.append(value)
                    continue
            elif (kind is list or kind is tuple) and len(value) == size and base == ir.REAL \
                    and set(map(type, value)) == FLOAT_ONLY:
                values.append(tuple(value))
                continue
            values.append(convert_value(name, base, size, value))
        overrides: dict[int, int] = {}
        if len(inputs) != len(self._input_specs):
            for key, value in inputs.items():
                if key in self._input_set:
                    continue
                index = self._state_sensor_index.get(key)
                if index is None:
                    raise InputValueError(f"unknown input `{key}`")
                overrides[index] = convert_count(key, value)
        return (self._round_inputs(values) if self._float else tuple(values)), overrides

    def _round_inputs(self, values: Sequence[Any]) -> tuple:
        """Float runs: every real input value rounded to a numpy float32 (C's ``(float)``;
        beyond the largest float, ±inf)."""
        with np.errstate(over="ignore"):
            return tuple(np.float32(value) if kind == ir.REAL and size is None
                         else tuple(np.asarray(value, dtype=np.float32)) if kind == ir.REAL else value
                         for value, (_, kind, size) in zip(values, self._input_specs))

    def trusted_values(self, inputs: Mapping[str, Any]) -> tuple:
        """The input values of ``inputs`` in declaration order, *without* any check.

        For a host that produced the mapping itself with exactly the declared inputs, each
        of the declared type (float / bool, a list or tuple of floats of the declared
        length for an array): a forward model reading its own simulator, whose interface
        was checked once when it was built.  `convert_inputs` would return the same values
        (arrays as tuples rather than lists, which the compiled code reads alike), so the
        planner skips its per-call type checks, some 1.3 us per call on the Khepera
        inputs; it runs four times per tree node.  Anything else goes through
        `convert_inputs`.  Float runs round the real values to float32 as `convert_inputs` does.
        """
        values = self._pick_inputs(inputs)
        return self._round_inputs(values) if self._float else values

    def controller(self, behavior: int | str | tuple[int, ...] | None,
                   trusted: bool = False) -> Callable[[Mapping[str, Any]], dict]:
        """``behavior``'s `do` block, as the backend runs it, as a function ``inputs ->
        outputs``: `outputs` with the behavior resolved once, and with ``trusted`` inputs
        read by `trusted_values` (a forward model calls it every simulated tick, so the
        per-call checks add up).  A tuple is a running set (rule ebn, `running_set`): the
        defaults, then each behavior's block in grant order, as its tick's outputs are."""
        if behavior is None or not trusted:
            return lambda inputs: self.outputs(behavior, inputs)
        index = tuple(map(self.index, behavior)) if isinstance(behavior, tuple) else self.index(behavior)
        outputs, counts = self.backend.outputs, self._init_counts
        pick = self.trusted_values if self._float else self._pick_inputs
        return lambda inputs: outputs(index, pick(inputs), counts)

    # --- the tick -------------------------------------------------------------------------

    def evaluate(self, values: tuple, counts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Sensor truths (bool[S]) and goal activations (float[G], in [0, 1]) for
        converted input ``values`` and proposition ``counts``."""
        return self.backend.evaluate(values, counts)

    def spread(self, state: State, inputs: Mapping[str, Any],
               counts: Sequence[int] | np.ndarray | None = None) -> Spread:
        """Run one tick's spreading and threshold loop from ``state``; ``state`` is not changed.

        ``counts`` (one per sensor) replaces the state's proposition counts for this tick
        (a world reporting them); state propositions named in ``inputs`` then override
        single counts.  The counts used are in the result and become the state's on commit.
        """
        values, overrides = self.convert_inputs(inputs)
        if counts is None:
            tick_counts = state.counts
        else:
            tick_counts = np.asarray(counts, dtype=np.int64)
            if tick_counts.shape != (len(self.sensor_names),):
                raise InputValueError(f"counts must have one entry per sensor ({len(self.sensor_names)})")
        if overrides:
            tick_counts = tick_counts.copy()
            for index, count in overrides.items():
                tick_counts[index] = count
        return self.backend.spread(state, values, tick_counts)

    def spread_evaluated(self, state: State, truths: np.ndarray, goals: np.ndarray,
                         counts: np.ndarray | None = None, values: tuple = ()) -> Spread:
        """`spread` from already evaluated sensor truths (bool[S]) and goal activations
        (float[G]): for hosts that predict propositions rather than inputs, and for tests
        that drive the spreading rules directly."""
        if self.ebn is not None:     # truths in [0, 1]
            return self.ebn.spread_evaluated(state, truths, goals, state.counts if counts is None else counts, values)
        truths = np.asarray(truths, dtype=bool)      # the pattern cache keys on a bool array's bytes
        goals = np.asarray(goals, dtype=self.dtype)
        return self.backend.spread_evaluated(state, truths, goals, state.counts if counts is None else counts, values)

    def successor(self, state: State, spread: Spread, behavior: int | str | None) -> State:
        """The state after ``spread`` commits ``behavior`` (None: nothing ran); pure.

        A behavior that runs is reset as if selected: its activation becomes 0 and θ
        returns to its initial value (each switchable by `reset_winner` / `reset_theta`).
        Raises ValueError when ``behavior`` is not executable in this tick.
        """
        if self.ebn is not None:
            return self.ebn.successor(state, spread, None if behavior is None else self.index(behavior))
        activation = spread.activation.copy()
        theta = spread.theta_after
        if behavior is not None:
            index = self.index(behavior)
            if not spread.executable[index]:
                raise ValueError(f"behavior `{self.behavior_names[index]}` is not executable in this tick")
            if self.params.reset_winner:
                activation[index] = 0.0
            if self.params.reset_theta:
                theta = self._theta
        return State(activation, theta, spread.counts.copy(), spread.tick)

    def running_set(self, spread: Spread, behavior: int | str) -> tuple[int, ...]:
        """The behaviors that run when ``spread`` commits ``behavior``: under rule ebn the
        tick's whole running set for its first behavior (spec/semantics.md section 14),
        otherwise the behavior alone."""
        if self.ebn is not None:
            return self.ebn.running_set(spread, self.index(behavior))
        return (self.index(behavior),)

    def commit(self, state: State, spread: Spread, behavior: int | str | None) -> TickResult:
        """Make ``behavior`` the one that ran in ``spread``'s tick (None: nothing ran);
        writes ``state``.  Pass ``spread.winner`` for an ordinary tick, another
        executable behavior to force it (the planner's planned step)."""
        if self.ebn is not None:
            return self.ebn.commit(state, spread, None if behavior is None else self.index(behavior))
        selected = None if behavior is None else self.index(behavior)
        new = self.successor(state, spread, selected)
        state.activation, state.theta, state.counts, state.tick = new.activation, new.theta, new.counts, new.tick
        return TickResult(spread.tick, spread.theta, spread.theta_after, spread.rounds, spread.activation,
                          spread.executable, spread.winner, spread.truths, spread.goals, spread.counts,
                          spread.values, selected, self.outputs_for(selected, spread), selected != spread.winner)

    def tick(self, state: State, inputs: Mapping[str, Any], forced: int | str | None = None, *,
             counts: Sequence[int] | None = None) -> TickResult:
        """One whole tick: `spread` then `commit` (of ``forced`` when given)."""
        spread = self.spread(state, inputs, counts)
        return self.commit(state, spread, spread.winner if forced is None else forced)

    def outputs_for(self, behavior: int | None, spread: Spread) -> dict[str, float | bool]:
        """The outputs of a tick where ``behavior`` ran: defaults, then its `do` block."""
        return self.backend.outputs(behavior, spread.values, spread.counts, spread.truths)

    def outputs(self, behavior: int | str | tuple[int, ...] | None, inputs: Mapping[str, Any]) -> dict[str, float | bool]:
        """The outputs ``behavior``'s `do` block gives for ``inputs`` (a controller for
        forward models), without spreading; a tuple is a running set (see `controller`)."""
        values, overrides = self.convert_inputs(inputs)
        counts = self._init_counts
        if overrides:
            counts = counts.copy()
            for index, count in overrides.items():
                counts[index] = count
        if isinstance(behavior, tuple):
            return self.backend.outputs(tuple(map(self.index, behavior)), values, counts)
        return self.backend.outputs(None if behavior is None else self.index(behavior), values, counts)

    def apply_effects(self, counts: Sequence[int] | np.ndarray, behavior: int | str) -> np.ndarray:
        """Counts after ``behavior``'s add and delete lists act on ``counts`` (a new array).

        Delete first (decrement, floored at 0), then add (increment): a proposition in
        both lists ends true, as in STRIPS.  Under ``state = strips`` a delete sets the
        count to 0 and an add to 1.  Only sensors in the lists change.
        """
        add, delete = self._effects[self.index(behavior)]
        result = np.array(counts, dtype=np.int64)
        if self._strips:
            result[delete] = 0
            result[add] = 1
            return result
        result[delete] -= 1
        np.maximum(result, 0, out=result)
        result[add] += 1
        return result

    def apply_running(self, counts: Sequence[int] | np.ndarray, running: Sequence[int]) -> np.ndarray:
        """Counts after the behaviors of ``running`` (a tick's running set, rule ebn) act
        on ``counts`` together: every delete of every one of them first, then every add,
        so the result does not depend on their order and an add wins over a delete in the
        same tick (one behavior's own rule, `apply_effects`, extended to the set)."""
        result = np.array(counts, dtype=np.int64)
        effects = [self._effects[self.index(k)] for k in running]
        for _, delete in effects:
            if self._strips:
                result[delete] = 0
            else:
                result[delete] -= 1
                np.maximum(result, 0, out=result)
        for add, _ in effects:
            if self._strips:
                result[add] = 1
            else:
                result[add] += 1
        return result

    def terms(self, state: State, inputs: Mapping[str, Any]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Δ1, Δ2 and Δ3 of the first round of a tick from ``state`` (for tests and tools)."""
        values, overrides = self.convert_inputs(inputs)
        counts = state.counts.copy()
        for index, count in overrides.items():
            counts[index] = count
        if self.ebn is not None:
            return self.ebn.terms(state, values, counts)
        truths, goals = self.evaluate(values, counts)
        links = self.topology.links(truths)
        return (links.state_drive.copy(), self.topology.goal_drive(goals),
                self.topology.internal(state.activation, links))

    def executable(self, truths: np.ndarray) -> np.ndarray:
        """bool[B]: which behaviors can run under sensor ``truths`` (every precondition
        true; under ebn, a product of precondition truths above 0)."""
        if self.ebn is not None:
            return self.ebn.links.executability(np.asarray(truths, dtype=np.float64)) > 0.0
        return self.topology.executable(truths)

    def run(self, records: Iterable[Mapping[str, Any]], state: State | None = None) -> Iterator[TickResult]:
        """Tick once per input mapping of ``records`` from ``state`` (default: initial)."""
        state = state if state is not None else self.initial_state()
        for inputs in records:
            yield self.tick(state, inputs)


def _picker(names: tuple[str, ...]) -> Callable[[Mapping[str, Any]], tuple]:
    """``mapping -> tuple of mapping[name] for names`` in one C call (`operator.itemgetter`
    returns a bare value, not a 1-tuple, for a single name)."""
    if not names:
        return lambda mapping: ()
    if len(names) == 1:
        name = names[0]
        return lambda mapping: (mapping[name],)
    return operator.itemgetter(*names)
