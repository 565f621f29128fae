"""The tick of rule `ebn`: Dorer's Extended Behavior Networks (spec/semantics.md section 14).

What differs from the threshold loop, and so lives in its own engine behind the same link
plan (`bndsl.linkplan`): truths are reals in [0, 1]; a behavior keeps one activation per
goal (the contribution of largest magnitude) besides its main activation; and in every
round the behaviors are tried in descending executability × activation, each running
when it clears the execution floor and the thresholds of the resources it uses and finds
their units free, so several may run in one tick.

Symbols: β (beta) share of the previous activation kept, γ (gamma) gain of goal and
successor links, δ (delta) loss of protected-goal and conflictor links, θ (theta) a
resource's initial threshold, τ a truth, ι a goal's importance, r its relevance, ex an
effect's expectation (probability × the truth of its degree), σ the optional transfer
function.  The synchronous spread is vectorized over the link entries
(`runtime.ebn_absmax`), from what a truth pattern fixes, kept per pattern
(`runtime.ebn_patterns`); the sequential one, and a plain synchronous reference for tests
(`goal_activations_plain`), go behaviour by behaviour through `_row`, the one statement of
a behavior's per-goal absmax.
"""

from __future__ import annotations

import functools
import math
import struct
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from bndsl import ebnlinks, ir, linkplan
from bndsl.rules.ebn import EXECUTION_FLOOR, THRESHOLD_FLOOR
from bndsl.runtime import ebn_kernels, expressions
from bndsl.runtime.ebn_absmax import absmax, goal_sums, slot_layout
from bndsl.runtime.ebn_patterns import PATTERN_ENTRIES, PatternCache, PatternTerms
from bndsl.runtime.kernels import SMALL_NETWORK
from bndsl.runtime.python_backend import PythonBackend
from bndsl.runtime.tick import Spread, State, TickResult


@dataclass(eq=False)
class EbnState(State):
    """`State` plus what ebn carries between ticks: ``goal_activation`` float64[B, G]
    (each behavior's activation per goal) and ``thresholds`` float64[R] (per resource)."""

    goal_activation: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    thresholds: np.ndarray = field(default_factory=lambda: np.zeros(0))

    def copy(self) -> "EbnState":
        return EbnState(self.activation.copy(), self.theta, self.counts.copy(), self.tick,
                        self.goal_activation.copy(), self.thresholds.copy())

    def key(self) -> bytes:
        return (self.activation.tobytes() + self.goal_activation.tobytes() + self.thresholds.tobytes()
                + struct.pack("<d", self.theta) + self.counts.tobytes())


@dataclass(eq=False)
class EbnSpread(Spread):
    """`Spread` plus the ebn round's results: the behaviors granted in the last round
    (``running``, in grant order; ``winner`` is the first), each behavior's
    ``executability``, ``goal_activation`` after the last round, the resource
    ``thresholds`` that round compared with and which resources it ``requested``.
    ``truths`` are the sensors' truths τ (float64[S])."""

    running: tuple[int, ...] = ()
    executability: np.ndarray = field(default_factory=lambda: np.zeros(0))
    goal_activation: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    thresholds: np.ndarray = field(default_factory=lambda: np.zeros(0))
    requested: tuple[bool, ...] = ()
    thresholds_after: tuple[float, ...] = ()
    """The thresholds after the last round when its own running set runs."""


@dataclass(eq=False)
class EbnTickResult(TickResult):
    """A committed ebn tick: ``selected`` is the first of ``running``, ``forced`` whether
    the running set is not the round's own."""

    running: tuple[int, ...] = ()
    thresholds: np.ndarray = field(default_factory=lambda: np.zeros(0))


class EbnLinks:
    """The static link entries of an ebn network, from the link plan.

    Goal links: per added goal entry +γ, per deleted goal entry −δ (protected goal), each
    times the goal's strength ι·r and the entry's expectation.  Successor links: for an
    enabling pair (holder k', adder k) and each shared sensor p, k receives
    γ·(1 − τ(p))·σ(a_{k',g})·ex.  Conflictor links: for a conflicting pair (holder k',
    deleter k), −δ·τ(p)·σ(a_{k',g})·ex.  ``link_*`` holds successor entries, then
    conflictor entries, each in pair order; ``by_target`` orders them by receiving
    behavior (stable), which is the order of the absmax's ties.
    """

    def __init__(self, network: ir.Network):
        params = network.params
        self.plan = plan = linkplan.derive(network)
        B, G = plan.n_behaviors, plan.n_goals
        self.gamma, self.delta = float(params.gamma), float(params.delta)
        entries = ebnlinks.derive(network, plan)
        goals, links = entries.goals, entries.links
        self.goal_target = np.array([e.behavior for e in goals], dtype=np.intp)
        self.goal_goal = np.array([e.goal for e in goals], dtype=np.intp)
        self.goal_gain = np.array([e.gain for e in goals], dtype=np.float64)
        self.goal_prob = np.array([e.prob for e in goals], dtype=np.float64)
        self.goal_degree = np.array([e.degree for e in goals], dtype=np.intp)
        self.goal_cell = self.goal_target * G + self.goal_goal
        """Per goal entry its cell in a flat behavior-major [B, G] array."""
        self.n_links = len(links)
        self.link_source = np.array([e.source for e in links], dtype=np.intp)
        self.link_target = np.array([e.target for e in links], dtype=np.intp)
        self.link_sensor = np.array([e.sensor for e in links], dtype=np.intp)
        self.link_gain = np.array([e.gain for e in links], dtype=np.float64)
        self.link_successor = np.array([e.successor for e in links], dtype=bool)
        self.link_prob = np.array([e.prob for e in links], dtype=np.float64)
        self.link_degree = np.array([e.degree for e in links], dtype=np.intp)
        self.link_negated = np.array([e.negated for e in links], dtype=bool)
        """Per link entry, whether the holder's precondition is ``not p`` (truth 1 − τ(p))."""
        order = np.argsort(self.link_target, kind="stable")
        self.by_target = order
        self.rows_of = [[] for _ in range(B)]     # link entries into each behavior, tie order
        for entry in order.tolist():
            self.rows_of[int(self.link_target[entry])].append(entry)
        width = max((len(row) for row in plan.pre), default=0)
        self.pre_columns = np.full((B, width), -1, dtype=np.intp)
        self.pre_negated = np.zeros((B, width), dtype=bool)
        negated = [set(row) for row in plan.pre_negated] if plan.pre_negated else [set()] * B
        for k, row in enumerate(plan.pre):
            self.pre_columns[k, :len(row)] = row
            self.pre_negated[k, :len(row)] = [p in negated[k] for p in row]
        self.any_negated = bool(self.pre_negated.any())
        self.n_goals = G

    @staticmethod
    def _expectations(prob: np.ndarray, degree: np.ndarray, truths: np.ndarray) -> np.ndarray:
        """ex = prob · τ(degree), τ = 1 where an entry has no degree (prob itself when no
        entry has one: prob · 1.0 is prob)."""
        if not (degree >= 0).any():
            return prob
        graded = np.where(degree >= 0, truths[np.maximum(degree, 0)] if len(truths) else 1.0, 1.0)
        return prob * graded

    @functools.cached_property
    def layout(self) -> tuple[np.ndarray, np.ndarray, tuple[tuple[int, int], ...]]:
        """Every link entry slot by slot (`slot_layout`), laid out once."""
        return slot_layout(self, self.by_target)

    def executability(self, truths: np.ndarray) -> np.ndarray:
        """The product of every behavior's precondition truths (1 − τ for ``not p``), left
        to right from 1.0."""
        result = np.ones(self.plan.n_behaviors)
        padded = np.concatenate([truths, [1.0]])
        for column in range(self.pre_columns.shape[1]):
            values = padded[self.pre_columns[:, column]]
            if self.any_negated:
                values = np.where(self.pre_negated[:, column], 1.0 - values, values)
            result = result * values
        return result

    def goal_terms(self, truths: np.ndarray, strengths: np.ndarray) -> np.ndarray:
        """float64[B, G]: each behavior's goal or protected-goal link value per goal (0.0
        where it has none): (gain · ι·r) · ex."""
        return self.dense_terms(self.goal_values(self.goal_expectations(truths), strengths))

    def goal_expectations(self, truths: np.ndarray) -> np.ndarray:
        """Per goal entry its expectation ex."""
        return self._expectations(self.goal_prob, self.goal_degree, truths)

    def goal_values(self, goal_ex: np.ndarray, strengths: np.ndarray) -> np.ndarray:
        """Per goal entry its link value (gain · ι·r) · ex."""
        return (self.goal_gain * strengths[self.goal_goal]) * goal_ex

    def dense_terms(self, values: np.ndarray) -> np.ndarray:
        """float64[B, G]: the goal entries' ``values`` in their cells, 0.0 elsewhere."""
        terms = np.zeros((self.plan.n_behaviors, self.n_goals))
        if len(self.goal_target):
            terms[self.goal_target, self.goal_goal] = values
        return terms

    def link_factors(self, truths: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Per link entry, gain · (1 − λ) (successor) or gain · λ (conflictor), and ex; λ is
        the holder's precondition truth, τ(p) or for ``not p`` 1 − τ(p)."""
        if not self.n_links:
            return np.zeros(0), np.zeros(0)
        tau = truths[self.link_sensor]
        if self.any_negated:
            tau = np.where(self.link_negated, 1.0 - tau, tau)
        factor = self.link_gain * np.where(self.link_successor, 1.0 - tau, tau)
        return factor, self._expectations(self.link_prob, self.link_degree, truths)


def _row(links: EbnLinks, k: int, terms: np.ndarray, spread_from: np.ndarray, factor: np.ndarray,
         ex: np.ndarray) -> list[float]:
    """Behavior k's new per-goal activations: per goal, of its goal link and every link
    entry into it (in `EbnLinks` order), the value of largest magnitude; the first wins a
    tie, and nothing beats 0.0 but a nonzero value.  ``spread_from`` is σ(a) per behavior
    and goal as the link's holder is read."""
    row = []
    for g in range(links.n_goals):
        best = 0.0
        value = float(terms[k, g])
        if abs(value) > abs(best):
            best = value
        for entry in links.rows_of[k]:
            value = float(factor[entry]) * float(spread_from[links.link_source[entry], g]) * float(ex[entry])
            if abs(value) > abs(best):
                best = value
        row.append(best)
    return row


def goal_activations_plain(links: EbnLinks, terms: np.ndarray, spread_from: np.ndarray, factor: np.ndarray,
                           ex: np.ndarray) -> np.ndarray:
    """The synchronous per-goal activations, behavior by behavior (the reference the
    vectorized `ebn_absmax.goal_activations` is tested against)."""
    return np.array([_row(links, k, terms, spread_from, factor, ex) for k in range(links.plan.n_behaviors)],
                    dtype=np.float64).reshape(links.plan.n_behaviors, links.n_goals)


class EbnEngine(PythonBackend):
    """The ``py`` tick backend of rule `ebn` (`runtime.tick_backend.RULE_BACKENDS`): the
    Python backend's compiled sensors, goals and `do` blocks, this rule's tick, and the
    states and commits the interpreter hands over to it (running sets, thresholds)."""

    name = "py"

    def __init__(self, network: ir.Network, rule: str, topology=None, engine: str | None = None):
        """``engine``: ``"compiled"`` (the written-out round of `runtime.ebn_kernels`) or
        ``"numpy"``; None chooses the written-out round up to `kernels.SMALL_NETWORK`
        behaviors.  Both give the same bits."""
        self.network = network
        self._compile(network)
        params = network.params
        self.params = params
        self.behavior_names = tuple(b.name for b in network.behaviors)
        self.goal_names = tuple(g.name for g in network.goals)
        self.sensor_names = tuple(s.name for s in network.sensors)
        self._init_counts = np.array(list(network.init) or [0] * len(network.sensors), dtype=np.int64)
        self.links = EbnLinks(network)
        self._patterns = PatternCache(self.links, entry_terms=params.order == "sequential")
        self._held_lists: dict[bytes, list] = {}
        """The sensor lists of the truth patterns the counts alone give (`_perceive`):
        read, never written, by the goals' expressions."""
        self.resource_names = tuple(r.name for r in network.resources)
        self._units = np.array([r.units for r in network.resources], dtype=np.int64)
        self._uses = [tuple(b.uses) for b in network.behaviors]
        self._truth_sensor = np.array([s.truth for s in network.sensors], dtype=bool)
        self._beta, self._theta = float(params.beta), float(params.theta)
        self._reduction = float(params.theta_reduction)
        self._sequential = params.order == "sequential"
        self._importance = np.array([g.importance for g in network.goals], dtype=np.float64)
        self._goals_and_strengths = expressions.compile_function(
            "goals_and_strengths", "v, s", _goals_and_strengths_source(network), f"<{network.name} goals>")
        self._assigned = [tuple(network.outputs[a.output].name for a in b.actions) for b in network.behaviors]
        self._state_sensors = [i for i, sensor in enumerate(network.sensors) if sensor.is_state]
        self._template = [0.0 if sensor.truth else False for sensor in network.sensors]
        order = list(network.sensor_order)
        self._sensor_order = sorted(order) if self._all_computed else order
        self._whole_list = self._all_computed and not self._state_sensors
        computed = set(order)
        self._counted = all(sensor.is_state or i in computed for i, sensor in enumerate(network.sensors))
        self._stop_early = all(self._uses) and len(self._uses) > SMALL_NETWORK
        """Whether the grant looks for the point where no later behavior can run: when every
        behavior uses a resource, and the order is long enough for the test to pay."""
        self._fewest_units = [min((units for uses in self._uses for r, units in uses if r == resource),
                                  default=math.inf) for resource in range(len(self.resource_names))]
        self._indices = range(len(network.behaviors))
        self._unit_list = tuple(self._units.tolist())
        self._concurrent = bool(params.concurrent)
        self._any_do_reads_sensors = any(self._do_reads_sensors)
        compiled = engine == "compiled" or (engine is None and len(network.behaviors) <= SMALL_NETWORK)
        self.engine = "compiled" if compiled else "numpy"
        transfer = (float(params.gain), float(params.sigma)) if params.transfer else None
        self._prepare, self._round = ebn_kernels.compile_round(
            self.links, self._beta, self._sequential, transfer, network.name) if compiled else (None, None)

    # --- states and inputs ----------------------------------------------------------------

    def initial_state(self) -> EbnState:
        B, G = len(self.behavior_names), len(self.goal_names)
        return EbnState(np.zeros(B), self._theta, self._init_counts.copy(), 0, np.zeros((B, G)),
                        np.full(len(self.resource_names), self._theta))

    def _sensor_list(self, truths: np.ndarray) -> list:
        """Sensor values as expressions read them: bools, and reals for truth sensors."""
        return [float(t) if truth else bool(t) for t, truth in zip(truths.tolist(), self._truth_sensor.tolist())]

    def _current(self, values: tuple, counts: np.ndarray) -> list:
        """Every sensor's value as expressions read it (bools; reals for truth sensors)."""
        return self._perceive(values, counts)[0]

    def _perceive(self, values: tuple, counts: np.ndarray) -> tuple[list, np.ndarray, bytes | None]:
        """`_current`'s list, the truths τ it gives (float64[S]) and a short key of the
        truth pattern when there is one (`PatternCache.terms`); state propositions
        straight from the counts when every other sensor is computed."""
        if self._whole_list:              # every sensor computed, returned in index order
            current = self._sensor_fn(values, list(self._template))
            return current, np.array(current, dtype=np.float64), None
        if self._counted:                 # each sensor is a state proposition or computed
            held = counts > 0
            truths = held.astype(np.float64)
            if not self._sensor_order:    # the counts alone: one byte a sensor is the pattern
                key = held.tobytes()
                current = self._held_lists.get(key)
                if current is None:
                    if len(self._held_lists) >= PATTERN_ENTRIES:
                        self._held_lists.clear()
                    current = self._held_lists[key] = held.tolist()
                return current, truths, key
            current = held.tolist()
            computed = self._sensor_fn(values, current)
            for i, value in zip(self._sensor_order, computed):
                current[i] = value
            truths[self._computed] = computed
            return current, truths, None
        current = list(self._template)
        for i, c in zip(self._state_sensors, counts[self._state_sensors].tolist()):
            current[i] = c > 0
        if self._sensor_order:
            for i, value in zip(self._sensor_order, self._sensor_fn(values, current)):
                current[i] = value
        return current, np.array(current, dtype=np.float64), None

    def evaluate(self, values: tuple, counts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Sensor truths τ (float64[S] in [0, 1]) and the goals' activations (float64[G])."""
        current = self._current(values, counts)
        goals, _ = self._goals_and_strengths(values, current)
        return np.array(current, dtype=np.float64), np.array(goals, dtype=np.float64)

    def strengths(self, values: tuple, truths: np.ndarray, current: list | None = None) -> np.ndarray:
        """Each goal's strength ι · r (``current``: the sensors as `_current` gives them)."""
        sensors = current if current is not None else self._sensor_list(truths)
        return np.array(self._goals_and_strengths(values, sensors)[1], dtype=np.float64)

    # --- the tick -------------------------------------------------------------------------

    def spread(self, state: EbnState, values: tuple, counts: np.ndarray) -> EbnSpread:
        """The tick's rounds from ``state`` on converted input ``values`` and ``counts``."""
        current, truths, key = self._perceive(values, counts)
        goals, strengths = self._goals_and_strengths(values, current)
        return self._spread(state, truths, current, np.array(goals, dtype=np.float64), strengths, counts, values, key)

    def spread_evaluated(self, state: EbnState, truths, goals, counts=None, values: tuple = (),
                         strengths: np.ndarray | None = None) -> EbnSpread:
        """Up to `max_rounds` rounds of spreading and granting; the first round that grants
        a behavior ends the tick.  ``strengths`` (ι·r per goal) defaults to the goals'
        relevance evaluated on ``values``."""
        truths = np.asarray(truths, dtype=np.float64)
        goals = np.asarray(goals, dtype=np.float64)
        if strengths is None:
            strengths = self.strengths(values, truths)
        strengths = np.asarray(strengths, dtype=np.float64)
        return self._spread(state, truths, truths.tolist(), goals, strengths.tolist(), counts, values)

    def _spread(self, state: EbnState, truths: np.ndarray, truth_list: list, goals: np.ndarray,
                strengths: list[float], counts, values: tuple, key: bytes | None = None) -> EbnSpread:
        if self._round is not None:
            rounds, running, tested, requested, thresholds, activation, per_goal, executability, executable = \
                self._written_out_rounds(state, truth_list, strengths)
        else:
            rounds, running, tested, requested, thresholds, activation, per_goal, executability, executable = \
                self._numpy_rounds(state, truths, np.array(strengths, dtype=np.float64), key)
        theta = min(tested) if tested else EXECUTION_FLOOR
        spread = EbnSpread(state.tick + 1, theta, theta, rounds, activation, executable,
                           running[0] if running else None, truths, goals,
                           state.counts if counts is None else counts, values,
                           running=running, executability=executability, goal_activation=per_goal,
                           thresholds=np.array(tested, dtype=np.float64), requested=tuple(requested),
                           thresholds_after=tuple(thresholds))
        self._held = (state, spread)
        return spread

    def _written_out_rounds(self, state: EbnState, truths: list, strengths: list[float]):
        """The rounds of the written-out engine (`runtime.ebn_kernels`), over lists."""
        P, a = state.goal_activation.ravel().tolist(), state.activation.tolist()
        e, GT, F, X = self._prepare(truths, strengths)
        thresholds = tested = state.thresholds.tolist()
        running: tuple[int, ...] = ()
        requested: list[bool] = [False] * len(thresholds)
        rounds, indices, grant, round_ = 0, self._indices, self._grant, self._round
        for rounds in range(1, self.params.max_rounds + 1):
            P, a, value = round_(P, a, e, GT, F, X)
            tested = thresholds
            order = sorted(indices, key=value.__getitem__, reverse=True)      # descending, ties by index
            running, requested, thresholds = grant(order, value, tested)
            if running:
                break
        executability = np.array(e, dtype=np.float64)
        return (rounds, running, tested, requested, thresholds, np.array(a, dtype=np.float64),
                np.array(P, dtype=np.float64).reshape(state.goal_activation.shape), executability,
                executability > 0.0)

    def _numpy_rounds(self, state: EbnState, truths: np.ndarray, strengths: np.ndarray, key: bytes | None):
        """The rounds of the numpy engine, vectorized over the link entries, from the
        pattern's terms (`runtime.ebn_patterns`)."""
        pattern = self._patterns.terms(truths, key)
        own = self.links.goal_values(pattern.goal_ex, strengths)
        executability = pattern.executability
        activation, per_goal = state.activation, state.goal_activation
        thresholds = tested = state.thresholds.tolist()
        running: tuple[int, ...] = ()
        requested: list[bool] = [False] * len(thresholds)
        rounds = 0
        for rounds in range(1, self.params.max_rounds + 1):
            per_goal = self._spread_goals(per_goal, own, pattern)
            activation = activation * self._beta + goal_sums(per_goal)
            tested = thresholds
            running, requested, thresholds = self._grant(*grant_order(executability * activation), tested)
            if running:
                break
        return (rounds, running, tested, requested, thresholds, activation, per_goal, executability,
                pattern.executable)

    def _spread_goals(self, previous: np.ndarray, own: np.ndarray, pattern: PatternTerms) -> np.ndarray:
        """One round's per-goal activations from ``previous``; ``own`` the goal entries'
        link values."""
        transfer = self._transfer
        if not self._sequential:         # reads σ(previous) only: no copy without a transfer
            spread_from = transfer(previous) if self.params.transfer else previous
            return absmax(self.links, own, spread_from, pattern.active)
        terms, factor, ex = self.links.dense_terms(own), pattern.factor, pattern.ex
        current = previous.copy()
        spread_from = transfer(current)
        for k in range(len(current)):
            current[k] = _row(self.links, k, terms, spread_from, factor, ex)
            spread_from[k] = transfer(current[k])
        return current

    def _transfer(self, values: np.ndarray) -> np.ndarray:
        """σ: the identity, or with `transfer` the logistic 1/(1 + exp(gain · (sigma − a)))
        (with the C library's exp, as the written-out round and the C code use it)."""
        if not self.params.transfer:
            return values.copy()
        gain, sigma = float(self.params.gain), float(self.params.sigma)
        flat = [1.0 / (1.0 + math.exp(gain * (sigma - x))) for x in values.ravel().tolist()]
        return np.array(flat, dtype=np.float64).reshape(values.shape)

    def _grant(self, order: list[int], value: Sequence[float] | np.ndarray,
               thresholds: list[float]) -> tuple[tuple[int, ...], list[bool], list[float]]:
        """The behaviors granted in one round, in grant order, the resources requested,
        and the thresholds after the round (`_next_thresholds`).

        ``order`` is the behaviors by descending value v (executability × activation),
        ties in declaration order; ``value`` maps each of them to its value; ``order`` may end at
        the first below the execution floor (`grant_order`).
        One runs when its value is at least the execution floor and, resource by resource
        (ascending), at least the resource's threshold (testing it marks the resource
        requested) with its units free; its units are then taken.
        Without `concurrent` only the first behavior tried may run.
        """
        free = list(self._unit_list)
        requested = [False] * len(thresholds)
        taken = [False] * len(thresholds)
        running = []
        for k in order:
            activity = value[k]
            if activity < EXECUTION_FLOOR:
                break                    # every later one is below the floor too
            granted = True
            for resource, units in self._uses[k]:
                requested[resource] = True
                if activity < thresholds[resource] or units > free[resource]:
                    granted = False
                    break
            if granted:
                for resource, units in self._uses[k]:
                    free[resource] -= units
                    taken[resource] = True
                running.append(k)
            elif self._stop_early and all(requested) and all(
                    activity < t or f < fewest for t, f, fewest in zip(thresholds, free, self._fewest_units)):
                break     # no later behavior (value at most this one's) passes any resource
            if not self._concurrent:
                break
        theta, reduction = self._theta, self._reduction
        after = [theta if took else (max(t - reduction, THRESHOLD_FLOOR) if asked else t)
                 for t, asked, took in zip(thresholds, requested, taken)]
        return tuple(running), requested, after

    def _next_thresholds(self, tested: list[float], requested, running) -> list[float]:
        """After a round: a resource whose units were taken returns to θ; another that was
        requested loses `theta_reduction`, down to 1e-5; the rest keep theirs."""
        if not tested:
            return []
        taken = {resource for k in running for resource, _ in self._uses[k]}
        return [self._theta if r in taken else (max(t - self._reduction, THRESHOLD_FLOOR) if requested[r] else t)
                for r, t in enumerate(tested)]

    def running_set(self, spread: EbnSpread, behavior) -> tuple[int, ...]:
        """What runs when ``behavior`` is committed: the round's own running set for its
        winner, a forced behavior alone otherwise (None: nothing)."""
        if behavior is None:
            return ()
        index = int(behavior)
        if spread.running and index == spread.running[0]:
            return spread.running
        if not spread.executable[index]:
            raise ValueError(f"behavior `{self.behavior_names[index]}` is not executable in this tick")
        return (index,)

    def successor(self, state: EbnState, spread: EbnSpread, behavior) -> EbnState:
        running = self.running_set(spread, behavior)
        return EbnState(spread.activation.copy(), state.theta, spread.counts.copy(), spread.tick,
                        spread.goal_activation.copy(), self._thresholds_after(spread, running))

    def _unchanged_after(self, state: EbnState, spread: EbnSpread) -> EbnState:
        return self.successor(state, spread, None)

    def _thresholds_after(self, spread: EbnSpread, running: tuple[int, ...]) -> np.ndarray:
        """The thresholds after ``running`` ran in ``spread``'s tick: its resources back at
        θ, the other requested ones lowered (the round's own result for its own set)."""
        after = spread.thresholds_after if running == spread.running else self._next_thresholds(
            spread.thresholds.tolist(), list(spread.requested), running)
        return np.array(after, dtype=np.float64)

    def commit(self, state: EbnState, spread: EbnSpread, behavior) -> EbnTickResult:
        running = self.running_set(spread, behavior)
        state.thresholds = self._thresholds_after(spread, running)
        state.activation, state.counts, state.tick = spread.activation.copy(), spread.counts.copy(), spread.tick
        state.goal_activation = spread.goal_activation.copy()
        return EbnTickResult(spread.tick, spread.theta, spread.theta_after, spread.rounds, spread.activation,
                             spread.executable, spread.winner, spread.truths, spread.goals, spread.counts,
                             spread.values, running[0] if running else None,
                             self.outputs_of(running, spread.values, spread.truths),
                             running != spread.running, running=running, thresholds=spread.thresholds)

    def outputs_of(self, running, values: tuple, truths: np.ndarray) -> dict[str, float | bool]:
        """Defaults, then the outputs each running behavior's `do` block assigns, in grant
        order (the checker keeps concurrent writers apart).  A `do` block returns every
        output, the defaults where it assigns none, so the first one's result is the start."""
        if not running:
            return dict(self._defaults)
        sensors = self._sensor_list(truths) if self._any_do_reads_sensors else None
        outputs = self._do[running[0]](values, sensors)
        for k in running[1:]:
            assigned = self._do[k](values, sensors)
            for name in self._assigned[k]:
                outputs[name] = assigned[name]
        return outputs

    def outputs(self, behavior: int | tuple[int, ...] | None, values: tuple, counts: np.ndarray,
                truths: np.ndarray | None = None) -> dict[str, float | bool]:
        """The outputs when ``behavior`` alone runs, or a running set (a tuple, in grant
        order) together (None: the defaults)."""
        if behavior is None:
            return dict(self._defaults)
        if truths is None:
            truths = self.evaluate(values, counts)[0]
        return self.outputs_of(behavior if isinstance(behavior, tuple) else (behavior,), values, truths)

    def terms(self, state: EbnState, values: tuple, counts: np.ndarray):
        """The first round's goal-link terms, spread per-goal activations and the
        activation after it (for tests and tools: ebn has no Δ1/Δ2/Δ3)."""
        current = self._current(values, counts)
        truths = np.array(current, dtype=np.float64)
        pattern = self._patterns.terms(truths)
        own = self.links.goal_values(pattern.goal_ex, self.strengths(values, truths, current))
        per_goal = self._spread_goals(state.goal_activation, own, pattern)
        return self.links.dense_terms(own), per_goal, state.activation * self._beta + goal_sums(per_goal)


def grant_order(value: np.ndarray) -> tuple[list[int], np.ndarray]:
    """The behaviors by descending ``value``, ties by index, as far as the grant can go
    (it stops at the first below the execution floor, so only those at or above it are
    sorted: a few dozen of a thousand), and ``value`` itself: the grant compares the few
    it reads as numpy scalars, which costs less than listing them."""
    candidates = np.flatnonzero(value >= EXECUTION_FLOOR)
    return candidates[np.argsort(-value[candidates], kind="stable")].tolist(), value


def _goals_and_strengths_source(network: ir.Network) -> list[str]:
    """The body of ``goals_and_strengths(v, s) -> (goal activations, strengths ι · r)``:
    a goal named after a sensor wants it, 1 − τ (1 − (1 − τ) for ``goal not p``); a goal
    with an expression has its value clipped to [0, 1]; the relevance r is clipped the
    same way (a sensor's value already is), 1 without one."""
    goals, strengths = [], []
    for goal in network.goals:
        condition = f"(1.0 - s[{goal.sensor}])" if goal.negated else f"s[{goal.sensor}]"     # `goal not p`: 1 − τ
        goals.append(f"_clip({expressions.to_python(goal.expr)})" if goal.expr is not None else f"(1.0 - {condition})")
        importance = expressions.real_literal(float(goal.importance))
        if goal.relevance is None:
            strengths.append(importance)
        elif isinstance(goal.relevance, ir.SensorRef):     # a truth, or a bool: already in [0, 1]
            strengths.append(f"{importance} * s[{goal.relevance.index}]")
        else:
            strengths.append(f"{importance} * _clip({expressions.to_python(goal.relevance)})")
    return [f"return [{', '.join(goals)}], [{', '.join(strengths)}]"]


def finite(state: EbnState) -> bool:
    """Whether every number an ebn state carries is finite."""
    return bool(np.isfinite(state.activation).all() and np.isfinite(state.goal_activation).all()
                and np.isfinite(state.thresholds).all() and math.isfinite(state.theta))
