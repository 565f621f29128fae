"""The spreading-activation interpreter: one `Interpreter` per network, many `State`s.

Shape, and why:

- `Interpreter` is built once from an `ir.Network` (expressions compiled, link lists
  prepared) and is stateless afterwards, so one interpreter serves the real run, the
  planner's tree nodes and the tests at once.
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
import struct
from dataclasses import dataclass, field
from typing import Any, Callable, Iterable, Iterator, Mapping, Sequence

import numpy as np

from bndsl import ir, rules
from bndsl.runtime import expressions, kernels
from bndsl.runtime.inputs import FLOAT_ONLY, InputValueError, convert_count, convert_value
from bndsl.runtime.selection import TIE_TOLERANCE
from bndsl.runtime.spreading import TickLinks, Topology

_LINK_CACHE_ENTRIES = 512
_LINK_CACHE_LINKS = 2_000_000
"""The pattern cache holds at most 512 patterns and about this many links in all (a
10,000-behavior network's pattern is ~1 MB)."""
_COMPILE_TRIAL = 64
"""After this many patterns, stop generating kernels when most ticks bring a new pattern:
compiling (~0.3 ms) would then cost more than the numpy loop saves.  Results do not
change: both kernels compute the same bits."""


@dataclass(eq=False)
class State:
    """What one tick hands to the next.

    ``activation`` float64[B] (B behaviors, declaration order), ``theta`` the current
    threshold, ``counts`` int64[S] the count of every sensor (only state propositions'
    counts are read: true while positive), ``tick`` the number of ticks committed.
    """

    activation: np.ndarray
    theta: float
    counts: np.ndarray
    tick: int = 0

    def copy(self) -> "State":
        return State(self.activation.copy(), self.theta, self.counts.copy(), self.tick)

    def key(self) -> bytes:
        """An exact, hashable summary (activation, θ and counts; not the tick number):
        equal keys mean equal futures for equal inputs (the planner's transpositions)."""
        return self.activation.tobytes() + struct.pack("<d", self.theta) + self.counts.tobytes()


@dataclass(eq=False)
class Spread:
    """The outcome of one tick's spreading and threshold loop, before any selection.

    ``theta`` is the threshold the last round was compared with (the winner beat it);
    ``theta_after`` is θ after the loop (``theta`` when there is a winner, else lowered
    once more by the last empty round).  ``activation`` is after the last round, before
    any reset.  ``winner`` is the network's own choice (None when no round had a
    candidate).  ``values`` are the converted inputs, kept so that `commit` can run the
    selected behavior's `do` block on them.
    """

    tick: int
    theta: float
    theta_after: float
    rounds: int
    activation: np.ndarray
    executable: np.ndarray
    winner: int | None
    truths: np.ndarray
    goals: np.ndarray
    counts: np.ndarray
    values: tuple = field(repr=False, default=())


@dataclass(eq=False)
class TickResult(Spread):
    """A committed tick: the `Spread` plus the behavior that ran and the outputs.

    ``selected`` is the behavior that ran (the winner, or the forced behavior);
    ``forced`` is True when it differs from the network's own ``winner``.
    """

    selected: int | None = None
    outputs: dict[str, float | bool] = field(default_factory=dict)
    forced: bool = False


class Interpreter:
    """Runs one network's ticks; see the module docstring for the shape."""

    def __init__(self, network: ir.Network, rule: str | None = None, engine: str | None = None):
        """``engine``: ``"compiled"`` (the generated kernels of `runtime.kernels`) or
        ``"numpy"`` (the numpy loop), whatever the network's size; None chooses generated
        code up to `kernels.SMALL_NETWORK` behaviors and numpy above."""
        if engine not in (None, "compiled", "numpy"):
            raise ValueError(f"unknown engine `{engine}` (expected compiled or numpy)")
        self.network = network
        self.params = params = network.params
        self.rule = rules.get(rule or params.rule).name
        if params.max_rounds < 1:
            raise ValueError("max_rounds must be at least 1")
        if not params.gamma > 0:
            raise ValueError("gamma must be positive: the internal links are scaled by phi/gamma and delta/gamma")
        self.topology = Topology(network, self.rule)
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
        self._cap = float(params.pi) * len(network.behaviors)
        self._decay = float(params.theta_decay)
        self._compiled = engine == "compiled" or (engine is None and len(network.behaviors) <= kernels.SMALL_NETWORK)
        self.engine = "compiled" if self._compiled else "numpy"
        self._link_cache: dict[bytes, tuple] = {}
        topology = self.topology
        self._cache_entries = max(8, min(_LINK_CACHE_ENTRIES, _LINK_CACHE_LINKS // max(1, topology.n_pa + topology.n_pd)))
        self._lookups = 0
        self._misses = 0
        self._drive_fn = kernels.compile_drive(self.topology) if self._compiled else None
        self._compile(network)
        self._init_counts = np.array(list(network.init) or [0] * len(network.sensors), dtype=np.int64)
        if len(self._init_counts) != len(network.sensors):
            raise ValueError("network.init must give one count per sensor")
        add = [np.array(sorted(set(b.add_sensors)), dtype=np.intp) for b in network.behaviors]
        delete = [np.array(sorted(set(b.del_sensors)), dtype=np.intp) for b in network.behaviors]
        self._effects = list(zip(add, delete))
        self._strips = network.params.state == "strips"

    # --- compilation ----------------------------------------------------------------------

    def _compile(self, network: ir.Network) -> None:
        """Compile sensors, goals and `do` blocks once into Python functions."""
        to_py = expressions.to_python
        order = list(network.sensor_order)
        self._computed = np.array(order, dtype=np.intp)
        reads_sensors = any(expressions.reads_sensor(network.sensors[i].expr) for i in order) or any(
            g.expr is not None and expressions.reads_sensor(g.expr) for g in network.goals)
        self._needs_truth_list = reads_sensors
        lines = []
        for i in order:
            lines.append(f"x{i} = _bool({to_py(network.sensors[i].expr)})")
            if reads_sensors:
                lines.append(f"s[{i}] = x{i}")
        # With no state propositions every sensor is computed: return them in index order,
        # so `evaluate` builds the truth array in one call.
        self._all_computed = len(order) == len(network.sensors) and len(order) > 0
        returned = sorted(order) if self._all_computed else order
        lines.append("return [" + ", ".join(f"x{i}" for i in returned) + "]")
        self._sensor_fn = expressions.compile_function("sensors", "v, s", lines, f"<{network.name} sensors>")
        goal_exprs = [(j, g) for j, g in enumerate(network.goals) if g.expr is not None]
        self._goal_expr_index = np.array([j for j, _ in goal_exprs], dtype=np.intp)
        self._goal_fn = expressions.compile_function(
            "goals", "v, s", ["return [" + ", ".join(f"_clip({to_py(g.expr)})" for _, g in goal_exprs) + "]"],
            f"<{network.name} goals>")
        sensor_goals = [(j, g.sensor) for j, g in enumerate(network.goals) if g.expr is None]
        self._goal_sensor_index = np.array([j for j, _ in sensor_goals], dtype=np.intp)
        self._goal_sensor_target = np.array([s for _, s in sensor_goals], dtype=np.intp)
        self._n_goals = len(network.goals)
        self._all_goal_exprs = len(goal_exprs) == len(network.goals) and len(goal_exprs) > 0
        self._defaults = {o.name: (bool(o.default) if o.type.base == ir.BOOL else float(o.default))
                          for o in network.outputs}
        self._do = []
        self._do_reads_sensors = []
        for k, behavior in enumerate(network.behaviors):
            values = {name: (repr(value) if isinstance(value, bool) else expressions.real_literal(value))
                      for name, value in self._defaults.items()}
            for assign in behavior.actions:
                output = network.outputs[assign.output]
                cast = "_bool" if output.type.base == ir.BOOL else "_float"
                values[output.name] = f"{cast}({to_py(assign.expr)})"
            body = ["return {" + ", ".join(f"{name!r}: {code}" for name, code in values.items()) + "}"]
            self._do.append(expressions.compile_function(f"do_{k}", "v, s", body, f"<{behavior.name} do>"))
            self._do_reads_sensors.append(any(expressions.reads_sensor(a.expr) for a in behavior.actions))

    # --- states and inputs ----------------------------------------------------------------

    def initial_state(self) -> State:
        """All activations zero, θ at its initial value, counts from the program's `init`."""
        return State(np.zeros(len(self.behavior_names)), float(self.params.theta), self._init_counts.copy(), 0)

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
        return tuple(values), overrides

    def trusted_values(self, inputs: Mapping[str, Any]) -> tuple:
        """The input values of ``inputs`` in declaration order, *without* any check.

        For a host that produced the mapping itself with exactly the declared inputs, each
        of the declared type (float / bool, a list or tuple of floats of the declared
        length for an array): a forward model reading its own simulator, whose interface
        was checked once when it was built.  `convert_inputs` would return the same values
        (arrays as tuples rather than lists, which the compiled code reads alike), so the
        planner skips its per-call type checks, some 1.3 us per call on the Khepera
        inputs; it runs four times per tree node.  Anything else goes through
        `convert_inputs`.
        """
        return self._pick_inputs(inputs)

    def controller(self, behavior: int | str | None, trusted: bool = False) -> Callable[[Mapping[str, Any]], dict]:
        """``behavior``'s `do` block as a function ``inputs -> outputs``: `outputs` with the
        behavior resolved once, and with ``trusted`` inputs read by `trusted_values`
        (a forward model calls it every simulated tick, so the per-call checks add up)."""
        if behavior is None or not trusted:
            return lambda inputs: self.outputs(behavior, inputs)
        index = self.index(behavior)
        do, pick = self._do[index], self._pick_inputs
        if not self._do_reads_sensors[index]:
            return lambda inputs: do(pick(inputs), None)
        init_counts = self._init_counts

        def run(inputs: Mapping[str, Any]) -> dict:
            values = pick(inputs)
            return do(values, self.evaluate(values, init_counts)[0].tolist())
        return run

    # --- the tick -------------------------------------------------------------------------

    def evaluate(self, values: tuple, counts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Sensor truths (bool[S]) and goal activations (float[G], in [0, 1]) for
        converted input ``values`` and proposition ``counts``."""
        if self._all_computed:
            s = [False] * len(self.sensor_names) if self._needs_truth_list else None
            truths = np.array(self._sensor_fn(values, s), dtype=bool)
        else:
            truths = counts > 0
            if len(self._computed):
                s = truths.tolist() if self._needs_truth_list else None
                truths[self._computed] = self._sensor_fn(values, s)
        if self._all_goal_exprs:
            s = truths.tolist() if self._needs_truth_list else None
            return truths, np.array(self._goal_fn(values, s), dtype=np.float64)
        goals = np.zeros(self._n_goals)
        if len(self._goal_expr_index):
            s = truths.tolist() if self._needs_truth_list else None
            goals[self._goal_expr_index] = self._goal_fn(values, s)
        if len(self._goal_sensor_index):
            goals[self._goal_sensor_index] = 1.0 - truths[self._goal_sensor_target]
        return truths, goals

    def links(self, truths: np.ndarray) -> tuple[TickLinks, Callable | None, list[float]]:
        """The active links for one truth pattern and, for a small network, its compiled
        threshold loop (`runtime.kernels`) and Δ1 as a list; memoized, because patterns
        repeat a lot."""
        key = truths.tobytes()
        self._lookups += 1
        entry = self._link_cache.get(key)
        if entry is None:
            self._misses += 1
            if len(self._link_cache) >= self._cache_entries:
                self._link_cache.clear()
            links = self.topology.links(truths)
            loop = None
            if self._compiled and (self._misses <= _COMPILE_TRIAL or 2 * self._misses < self._lookups):
                loop = kernels.compile_loop(links, len(self.behavior_names), self._cap)
            entry = self._link_cache[key] = (links, loop, links.state_drive.tolist() if loop else None)
        return entry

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
        truths, goals = self.evaluate(values, tick_counts)
        return self.spread_evaluated(state, truths, goals, tick_counts, values)

    def spread_evaluated(self, state: State, truths: np.ndarray, goals: np.ndarray,
                         counts: np.ndarray | None = None, values: tuple = ()) -> Spread:
        """`spread` from already evaluated sensor truths (bool[S]) and goal activations
        (float[G]): for hosts that predict propositions rather than inputs, and for tests
        that drive the spreading rules directly."""
        truths = np.asarray(truths, dtype=bool)      # the pattern cache keys on a bool array's bytes
        goals = np.asarray(goals, dtype=np.float64)
        links, loop, state_drive = self.links(truths)
        params = self.params
        if loop is not None:
            drive = self._drive_fn(state_drive, goals.tolist())
            values_after, theta, theta_after, rounds, winner = loop(
                state.activation.tolist(), drive, state.theta, self._decay, params.max_rounds)
            activation = np.array(values_after, dtype=np.float64)
        else:
            drive = links.state_drive + self.topology.goal_drive(goals)
            activation, theta, theta_after, rounds, winner = kernels.numpy_loop(
                self.topology, links, state.activation, state.theta, drive, self._cap, self._decay,
                params.max_rounds)
        return Spread(state.tick + 1, theta, theta_after, rounds, activation, links.executable, winner,
                      truths, goals, state.counts if counts is None else counts, values)

    def successor(self, state: State, spread: Spread, behavior: int | str | None) -> State:
        """The state after ``spread`` commits ``behavior`` (None: nothing ran); pure.

        A behavior that runs is reset as if selected: its activation becomes 0 and θ
        returns to its initial value (each switchable by `reset_winner` / `reset_theta`).
        Raises ValueError when ``behavior`` is not executable in this tick.
        """
        activation = spread.activation.copy()
        theta = spread.theta_after
        if behavior is not None:
            index = self.index(behavior)
            if not spread.executable[index]:
                raise ValueError(f"behavior `{self.behavior_names[index]}` is not executable in this tick")
            if self.params.reset_winner:
                activation[index] = 0.0
            if self.params.reset_theta:
                theta = float(self.params.theta)
        return State(activation, theta, spread.counts.copy(), spread.tick)

    def commit(self, state: State, spread: Spread, behavior: int | str | None) -> TickResult:
        """Make ``behavior`` the one that ran in ``spread``'s tick (None: nothing ran);
        writes ``state``.  Pass ``spread.winner`` for an ordinary tick, another
        executable behavior to force it (the planner's planned step)."""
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
        if behavior is None:
            return dict(self._defaults)
        s = spread.truths.tolist() if self._do_reads_sensors[behavior] else None
        return self._do[behavior](spread.values, s)

    def outputs(self, behavior: int | str | None, inputs: Mapping[str, Any]) -> dict[str, float | bool]:
        """The outputs ``behavior``'s `do` block gives for ``inputs`` (a controller for
        forward models), without spreading."""
        values, overrides = self.convert_inputs(inputs)
        if behavior is None:
            return dict(self._defaults)
        index = self.index(behavior)
        s = None
        if self._do_reads_sensors[index]:
            counts = self._init_counts.copy()
            for i, c in overrides.items():
                counts[i] = c
            s = self.evaluate(values, counts)[0].tolist()
        return self._do[index](values, s)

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

    def terms(self, state: State, inputs: Mapping[str, Any]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Δ1, Δ2 and Δ3 of the first round of a tick from ``state`` (for tests and tools)."""
        values, overrides = self.convert_inputs(inputs)
        counts = state.counts.copy()
        for index, count in overrides.items():
            counts[index] = count
        truths, goals = self.evaluate(values, counts)
        links = self.topology.links(truths)
        return (links.state_drive.copy(), self.topology.goal_drive(goals),
                self.topology.internal(state.activation, links))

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
