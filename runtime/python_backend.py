"""The Python tick backend: sensors, goals and `do` blocks compiled to Python functions,
the threshold loop as a numpy loop or as generated kernels (`runtime.kernels`).

One `PythonBackend` per network, built once (expressions compiled, link lists prepared)
and stateless afterwards, as the protocol asks (`runtime.tick_backend`).  The links of a
sensor-truth pattern are memoized, because patterns repeat a lot.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from bndsl import ir, reals
from bndsl.runtime import expressions, kernels, selection
from bndsl.runtime.spreading import TickLinks, Topology
from bndsl.runtime.tick import Spread, State

_LINK_CACHE_ENTRIES = 512
_LINK_CACHE_LINKS = 2_000_000
"""The pattern cache holds at most 512 patterns and about this many links in all (a
10,000-behavior network's pattern is ~1 MB)."""
_COMPILE_TRIAL = 64
"""After this many patterns, stop generating kernels when most ticks bring a new pattern:
compiling (~0.3 ms) would then cost more than the numpy loop saves.  Results do not
change: both kernels compute the same bits."""


class PythonBackend:
    """The ``py`` backend: engine ``compiled`` (generated kernels) or ``numpy``; None
    chooses generated code up to `kernels.SMALL_NETWORK` behaviors and numpy above.  In
    float (``real``, `bndsl.reals`) only the numpy engine runs: float32 arrays and numpy
    float32 scalars in the loop and the expressions (``topology`` built in float too)."""

    name = "py"
    real = reals.DOUBLE
    dtype = np.float64
    _float = False
    """The precision (`bndsl.reals`): double unless the constructor is given float."""
    _held: tuple[State, Spread | None] | None = None
    """The working state: the last `State` restored or spread from, with that spread."""

    def __init__(self, network: ir.Network, rule: str, topology: Topology, engine: str | None = None,
                 real: str = reals.DOUBLE):
        params = network.params
        self.network = network
        self.topology = topology
        self.real = real = reals.check(real)
        self._float = real == reals.FLOAT
        self.dtype = np.float32 if self._float else np.float64
        rounded = reals.rounding(real)
        self._max_rounds = params.max_rounds
        # the C computes cap as π · (real)N and θ·decay in the same precision
        self._cap = self.dtype(rounded(params.pi)) * self.dtype(len(network.behaviors)) if self._float \
            else float(params.pi) * len(network.behaviors)
        self._decay = self.dtype(rounded(params.theta_decay)) if self._float else float(params.theta_decay)
        self._compiled = not self._float and (
            engine == "compiled" or (engine is None and len(network.behaviors) <= kernels.SMALL_NETWORK))
        self.engine = "compiled" if self._compiled else "numpy"
        self._link_cache: dict[bytes, tuple] = {}
        self._cache_entries = max(8, min(_LINK_CACHE_ENTRIES,
                                         _LINK_CACHE_LINKS // max(1, topology.n_enabling + topology.n_conflicting)))
        self._lookups = 0
        self._misses = 0
        self._drive_fn = kernels.compile_drive(topology) if self._compiled else None
        self._compile(network)

    def _compile(self, network: ir.Network) -> None:
        """Compile sensors, goals and `do` blocks once into Python functions."""
        real = self.real

        def to_py(expr: ir.Expr) -> str:
            return expressions.to_python(expr, real)

        def compile_function(name: str, params: str, lines: list[str], filename: str):
            function = expressions.compile_function(name, params, lines, filename, real)
            return function if real == reals.DOUBLE else _quiet(function)
        rounded = reals.rounding(real)
        order = list(network.sensor_order)
        self._computed = np.array(order, dtype=np.intp)
        reads_sensors = any(expressions.reads_sensor(network.sensors[i].expr) for i in order) or any(
            g.expr is not None and expressions.reads_sensor(g.expr) for g in network.goals)
        self._needs_truth_list = reads_sensors
        lines = []
        for i in order:
            cast = "_clip" if network.sensors[i].truth else "_bool"     # a truth sensor (rule ebn)
            lines.append(f"x{i} = {cast}({to_py(network.sensors[i].expr)})")
            if reads_sensors:
                lines.append(f"s[{i}] = x{i}")
        # With no state propositions every sensor is computed: return them in index order,
        # so `evaluate` builds the truth array in one call.
        self._all_computed = len(order) == len(network.sensors) and len(order) > 0
        returned = sorted(order) if self._all_computed else order
        lines.append("return [" + ", ".join(f"x{i}" for i in returned) + "]")
        self._sensor_fn = compile_function("sensors", "v, s", lines, f"<{network.name} sensors>")
        goal_exprs = [(j, g) for j, g in enumerate(network.goals) if g.expr is not None]
        self._goal_expr_index = np.array([j for j, _ in goal_exprs], dtype=np.intp)
        self._goal_fn = compile_function(
            "goals", "v, s", ["return [" + ", ".join(f"_clip({to_py(g.expr)})" for _, g in goal_exprs) + "]"],
            f"<{network.name} goals>")
        sensor_goals = [(j, g.sensor) for j, g in enumerate(network.goals) if g.expr is None]
        self._goal_sensor_index = np.array([j for j, _ in sensor_goals], dtype=np.intp)
        self._goal_sensor_target = np.array([s for _, s in sensor_goals], dtype=np.intp)
        self._n_sensors = len(network.sensors)
        self._n_goals = len(network.goals)
        self._all_goal_exprs = len(goal_exprs) == len(network.goals) and len(goal_exprs) > 0
        self._defaults = {o.name: (bool(o.default) if o.type.base == ir.BOOL else rounded(o.default))
                          for o in network.outputs}
        self._do = []
        self._do_reads_sensors = []
        self._do_sensing: list[Callable | None] = []
        """Per `do` block reading sensors: the block computing just those sensors itself,
        from the inputs and counts (``(v, c)``), for a call without the tick's truths (a
        forward model's controller) that would otherwise evaluate every sensor."""
        for k, behavior in enumerate(network.behaviors):
            values = {name: (repr(value) if isinstance(value, bool) else expressions.real_literal(value))
                      for name, value in self._defaults.items()}
            for assign in behavior.actions:
                output = network.outputs[assign.output]
                cast = "_bool" if output.type.base == ir.BOOL else "_float"
                values[output.name] = f"{cast}({to_py(assign.expr)})"
            body = ["return {" + ", ".join(f"{name!r}: {code}" for name, code in values.items()) + "}"]
            self._do.append(compile_function(f"do_{k}", "v, s", body, f"<{behavior.name} do>"))
            read: set[int] = set()
            for assign in behavior.actions:
                expressions.sensor_refs(assign.expr, read)
            self._do_reads_sensors.append(bool(read))
            self._do_sensing.append(compile_function(
                f"do_{k}_sensing", "v, c", ["s = {}", *self._sensing_lines(network, read), *body],
                f"<{behavior.name} do>") if read else None)

    def _sensing_lines(self, network: ir.Network, read: set[int]) -> list[str]:
        """Statements setting ``s[i]`` for the sensors in ``read`` and those they read, as
        `evaluate` computes them: a state proposition true while its count is positive,
        a computed sensor by its own line of the sensor function, in `sensor_order`."""
        needed, todo = set(), list(read)
        while todo:
            i = todo.pop()
            if i not in needed:
                needed.add(i)
                todo.extend(expressions.sensor_refs(network.sensors[i].expr, set()))
        lines = [f"s[{i}] = _bool(c[{i}] > 0)" for i in sorted(needed) if network.sensors[i].expr is None]
        for i in network.sensor_order:
            if i in needed:
                cast = "_clip" if network.sensors[i].truth else "_bool"
                lines.append(f"s[{i}] = {cast}({expressions.to_python(network.sensors[i].expr, self.real)})")
        return lines

    def evaluate(self, values: tuple, counts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        if self._all_computed:
            s = [False] * self._n_sensors if self._needs_truth_list else None
            truths = np.array(self._sensor_fn(values, s), dtype=bool)
        else:
            truths = counts > 0
            if len(self._computed):
                s = truths.tolist() if self._needs_truth_list else None
                truths[self._computed] = self._sensor_fn(values, s)
        if self._all_goal_exprs:
            s = truths.tolist() if self._needs_truth_list else None
            return truths, np.array(self._goal_fn(values, s), dtype=self.dtype)
        goals = np.zeros(self._n_goals, dtype=self.dtype)
        if len(self._goal_expr_index):
            s = truths.tolist() if self._needs_truth_list else None
            goals[self._goal_expr_index] = self._goal_fn(values, s)
        if len(self._goal_sensor_index):
            goals[self._goal_sensor_index] = 1.0 - truths[self._goal_sensor_target]
        return truths, goals

    def links(self, truths: np.ndarray) -> tuple[TickLinks, Callable | None, list[float] | None]:
        """The active links for one truth pattern and, with generated kernels, its compiled
        threshold loop and Δ1 as a list; memoized."""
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
                loop = kernels.compile_loop(links, self.topology.n_behaviors, self._cap)
            entry = self._link_cache[key] = (links, loop, links.state_drive.tolist() if loop else None)
        return entry

    def spread(self, state: State, values: tuple, counts: np.ndarray) -> Spread:
        truths, goals = self.evaluate(values, counts)
        return self.spread_evaluated(state, truths, goals, counts, values)

    def spread_evaluated(self, state: State, truths: np.ndarray, goals: np.ndarray,
                         counts: np.ndarray, values: tuple) -> Spread:
        links, loop, state_drive = self.links(truths)
        if loop is not None:
            drive = self._drive_fn(state_drive, goals.tolist())
            values_after, theta, theta_after, rounds, winner = loop(
                state.activation.tolist(), drive, state.theta, self._decay, self._max_rounds)
            activation = np.array(values_after, dtype=np.float64)
        else:
            drive = links.state_drive + self.topology.goal_drive(goals)
            activation, theta = state.activation, state.theta
            if self._float:       # a host may hand over a state it made in double
                activation, theta = np.asarray(activation, dtype=self.dtype), self.dtype(theta)
            activation, theta, theta_after, rounds, winner = kernels.numpy_loop(
                self.topology, links, activation, theta, drive, self._cap, self._decay, self._max_rounds)
        spread = Spread(state.tick + 1, theta, theta_after, rounds, activation, links.executable, winner,
                        truths, goals, counts, values)
        self._held = (state, spread)
        return spread

    select = staticmethod(selection.select)

    def restore(self, state: State) -> None:
        self._held = (state.copy(), None)

    def save(self) -> State:
        if self._held is None:
            raise ValueError("nothing restored or spread yet")
        state, spread = self._held
        return state.copy() if spread is None else self._unchanged_after(state, spread)

    def _unchanged_after(self, state: State, spread: Spread) -> State:
        """The state after ``spread``'s tick when nothing ran (`Interpreter.successor`)."""
        return State(spread.activation.copy(), spread.theta_after, spread.counts.copy(), spread.tick)

    def outputs(self, behavior: int | None, values: tuple, counts: np.ndarray,
                truths: np.ndarray | None = None) -> dict[str, float | bool]:
        if behavior is None:
            return dict(self._defaults)
        if not self._do_reads_sensors[behavior]:
            return self._do[behavior](values, None)
        if truths is not None:
            return self._do[behavior](values, truths.tolist())
        return self._do_sensing[behavior](values, counts)


def _quiet(function: Callable) -> Callable:
    """``function(v, s)`` without numpy's warnings: float32 code overflows to inf and
    divides by zero as C does, silently."""
    def run(v, s):
        with np.errstate(all="ignore"):
            return function(v, s)
    run.__source__ = getattr(function, "__source__", "")
    return run
