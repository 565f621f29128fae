"""The behavior search tree (Min, Kim & Cho, Figure 2; `spec/design.md` section 3).

At a decision point the root holds the network's state and the forward model's state.
Expanding a node runs the network's tick (spreading and the threshold loop, by the
interpreter: the semantics live there once) on the node's predicted observation; its
children are the ``breadth`` executable behaviors with the largest activation after
that tick, best first, each child's network state being the parent's with that behavior
committed (selected and reset) and its world state predicted by the forward model.
Expansion stops at ``depth``, where nothing is executable, or where every goal is
achieved.  The best leaf's path from the root is the plan.

Leaf scores (``plan { score = ... }``):

- an expression over the inputs, when the model predicts inputs (the paper ranks the
  Khepera leaves by light);
- otherwise the default, lexicographic: more goals achieved, then (when some goal is
  achieved) a shorter path, then the larger activation of the leaf's behavior;
- ``paper``: the literal f_goal + a_max, goals achieved plus the leaf's activation.

The best leaf is the first one, in best-first depth-first order, whose score no later
leaf beats strictly, so ties go to the path of better-ranked behaviors.  Every score
depends on the leaf alone (its observation, depth and activation), never on the path
above it: that is what makes the transposition table exact (see `SearchTree`).
"""

from __future__ import annotations

import math
import time

import numpy as np
from dataclasses import dataclass, field
from typing import Any, Hashable

from bndsl import ir
from bndsl.runtime import expressions
from bndsl.runtime.forward_model import Controller, ForwardModel, Observation
from bndsl.runtime.interpreter import Interpreter, State
from bndsl.runtime.selection import rank, select

# The leaf scores by the names a program (`score = default|paper|EXPR`), `--score` and every
# output use: one vocabulary.
SCORE_LEXICOGRAPHIC = "default"
SCORE_PAPER = "paper"
SCORE_EXPRESSION = "expression"



@dataclass(eq=False, slots=True)
class SearchNode:
    """One node of the behavior search tree: B_ij of Figure 2 with its a_ij.  (Slots: a
    decision builds hundreds, and attribute access and creation get cheaper.)

    ``behavior`` is the behavior whose selection led here (None at the root) and
    ``activation`` its activation in the parent's tick.  ``network_state`` is the
    network after that selection was committed (`Interpreter.successor`),
    ``model_state`` and ``observation`` the world the forward model predicts, ``goals``
    the goal activations there (``evaluation`` keeps the converted inputs, counts, sensor
    truths and goals, computed once per node and reused by its tick and its score).
    ``tick`` is this node's own `Spread` once expanded.

    The best-first search (`runtime.search`) runs a node's tick only where the ranking
    decides something, so its nodes may leave ``network_state``, ``observation`` and the
    activation unset: ``resolve`` (the search's) then computes the parent's tick on the
    first read of ``activation``.
    """

    parent: SearchNode | None
    behavior: int | None
    depth: int
    network_state: State | None
    model_state: Any
    observation: Observation | None
    known_activation: float | None
    goals: tuple[float, ...] = ()
    evaluation: tuple | None = field(default=None, repr=False)
    tick: Any = None
    children: list[SearchNode] = field(default_factory=list)
    stop: str | None = None
    """Why this node is a leaf: depth, dead_end, goals, transposition or frontier."""
    score: Any = None
    twin: SearchNode | None = None
    """For a transposition leaf, the earlier node with the same state and depth."""
    achieved: int = -1
    """How many goals are achieved (activation 0) here (counted from ``goals`` unless given)."""
    resolve: Any = field(default=None, repr=False)
    """The function giving a node's tick, for a node whose activation is read later."""

    def __post_init__(self) -> None:
        if self.achieved < 0:
            self.achieved = self.goals.count(0.0)

    @property
    def activation(self) -> float:
        """a_ij: this node's behavior's activation in its parent's tick (0 at the root)."""
        if self.known_activation is None:
            self.known_activation = float(self.resolve(self.parent).activation[self.behavior])
        return self.known_activation

    def path(self) -> list[SearchNode]:
        """The nodes from the root's first child down to this one."""
        nodes: list[SearchNode] = []
        node: SearchNode | None = self
        while node is not None and node.parent is not None:
            nodes.append(node)
            node = node.parent
        return nodes[::-1]


@dataclass
class SearchTree:
    """A built tree and its outcome.

    With ``transpositions`` a node whose (network state, model state, depth) equals an
    earlier node's is not expanded: its subtree would be a copy of the earlier one, every
    leaf score depends on the leaf alone, so each copied leaf ties with its original,
    which comes first and wins the tie.  The chosen leaf is therefore the plain tree's;
    only the node count shrinks.
    """

    root: SearchNode
    best: SearchNode
    score_mode: str
    nodes: int = 0
    expanded: int = 0
    ticks: int = 0
    """Network ticks the build ran (the best-first search runs fewer than it expands; the
    decision's real tick, reused at the root, is not counted)."""
    leaves: int = 0
    transposition_hits: int = 0
    seconds: float = 0.0
    cpu_seconds: float = 0.0
    """Process CPU time of the build (on a loaded machine far below ``seconds``)."""

    @property
    def sequence(self) -> tuple[int, ...]:
        return tuple(node.behavior for node in self.best.path())  # type: ignore[misc]


def rank_executable(activation, executable, limit: int, chooser=select) -> list[int]:
    """The ``limit`` executable behaviors of largest activation, best first: the
    selection rule's `selection.rank` with ``chooser`` (the tick backend's ``select``; so
    the first is the network's own winner whenever it has one, and ties break exactly as
    in a real tick) over Python lists, because with a handful of behaviors a numpy call
    costs more than the whole comparison."""
    remaining = np.flatnonzero(executable).tolist()
    values = activation.tolist()
    return rank(remaining, [values[i] for i in remaining], limit, chooser)


def node_step(interpreter: Interpreter, node: SearchNode) -> tuple[int, ...]:
    """The behaviors ``node``'s step runs: under rule ebn the parent's running set when
    ``node``'s behavior is its first (the node `Planner._predict` rolled with all of them),
    otherwise the behavior alone; nothing at the root.  A function of the tree alone, so
    a trace's tree record names the steps the planner predicted."""
    if node.behavior is None:
        return ()
    parent = node.parent
    if interpreter.ebn is not None and parent is not None and parent.tick is not None:
        return interpreter.running_set(parent.tick, node.behavior)
    return (node.behavior,)


def goal_activations(interpreter: Interpreter, observation: Observation, counts) -> tuple[float, ...]:
    """The goals' activations in ``observation``, without spreading; ``counts`` stand in
    when the observation carries none (a world without state propositions)."""
    values, overrides = interpreter.convert_inputs(observation.inputs)
    used = np.array(observation.counts if observation.counts else counts, dtype=np.int64)
    for index, count in overrides.items():      # state propositions named in the inputs
        used[index] = count
    return tuple(interpreter.evaluate(values, used)[1].tolist())


def score_mode(plan: ir.Plan, model: ForwardModel) -> str:
    """Which leaf score a tree uses: an expression needs a model that predicts inputs."""
    if plan.score == "paper":
        return SCORE_PAPER
    if plan.score is not None and not isinstance(plan.score, str) and model.predicts_inputs:
        return SCORE_EXPRESSION
    return SCORE_LEXICOGRAPHIC


class Planner:
    """Builds behavior search trees for one network against one forward model."""

    def __init__(self, interpreter: Interpreter, model: ForwardModel, plan: ir.Plan | None = None):
        self.interpreter = interpreter
        self.network: ir.Network = interpreter.network
        self.model = model
        self.plan_settings = plan or self.network.plan or ir.Plan()
        if self.plan_settings.breadth < 1 or self.plan_settings.depth < 1:
            raise ValueError("plan breadth and depth must be at least 1")
        self.score_mode = score_mode(self.plan_settings, model)
        self._controllers: dict[tuple[int, bool], Controller] = {}
        self._score_fn = None
        self._trusted = False
        self._last_counts: tuple = (None, None)
        self._last_inputs, self._last_conversion = None, None
        # the counts an observation without any stands on: the root state's, set by `build`
        self._no_counts = interpreter.initial_state().counts
        if self.score_mode == SCORE_EXPRESSION:
            self._score_fn = expressions.compile_expression(self.plan_settings.score,
                                                            getattr(interpreter, "real", "double"))
        self.learned: dict[Hashable, float] = {}
        """Distance-to-goal lower bounds the best-first searches of this run learned, by
        model key (`bndsl.runtime.search`)."""

    # --- scores ----------------------------------------------------------------------

    def score(self, node: SearchNode):
        """The leaf score of ``node`` (larger is better); see the module docstring."""
        if self._score_fn is not None:
            values, _, truths, _ = node.evaluation or self._evaluate(node.observation)
            value = float(self._score_fn(values, truths.tolist()))
            return -math.inf if math.isnan(value) else value
        achieved = node.achieved
        if self.score_mode == SCORE_PAPER:
            return achieved + node.activation
        return (achieved, -node.depth if achieved else 0, node.activation)

    # --- the tree --------------------------------------------------------------------

    def controller(self, behavior: int | tuple[int, ...]) -> Controller:
        """The `do` block of ``behavior`` (or of a running set, a tuple) as a function of
        the inputs (cached).  With a model whose inputs are trusted
        (`ForwardModel.trusted_inputs`) the controller reads them without re-validating
        them on every simulated tick."""
        trusted = self.model.trusted_inputs
        found = self._controllers.get((behavior, trusted))
        if found is None:
            found = self._controllers[(behavior, trusted)] = self.interpreter.controller(behavior, trusted)
        return found

    def _key(self, node: SearchNode) -> Hashable | None:
        model_key = self.model.key(node.model_state)
        if model_key is None:
            return None
        state = node.network_state
        if node.observation.counts:
            # The model supplies the counts of every tick, so the state's own copy of the
            # previous tick's counts has no future: leave it out of the key.
            return (node.depth, state.activation.tobytes(), state.theta, model_key)
        return (node.depth, state.key(), model_key)

    def _evaluate(self, observation: Observation) -> tuple:
        """``(values, counts, truths, goals)`` of an observation, as `Interpreter.spread`
        computes them: converted inputs, the counts (the observation's, else the root
        state's, then any state proposition named in the inputs), sensor truths, goals."""
        inputs = observation.inputs
        if self._trusted:
            values, overrides = self.interpreter.trusted_values(inputs), None
        elif inputs is self._last_inputs:
            values, overrides = self._last_conversion
        else:
            values, overrides = self._last_conversion = self.interpreter.convert_inputs(inputs)
            self._last_inputs = inputs
        given = observation.counts
        if not given:
            counts = self._no_counts
        elif given is self._last_counts[0]:      # a model hands out one tuple for all nodes
            counts = self._last_counts[1]
        else:
            counts = np.asarray(given, dtype=np.int64)
            self._last_counts = (given, counts)
        if overrides:
            counts = counts.copy()
            for index, count in overrides.items():
                counts[index] = count
        truths, goals = self.interpreter.evaluate(values, counts)
        return values, counts, truths, goals

    def _node(self, parent: SearchNode | None, behavior: int | None, depth: int, network_state: State,
              model_state: Any, activation: float) -> SearchNode:
        observation = self.model.observe(model_state)
        evaluation = self._evaluate(observation)
        return SearchNode(parent, behavior, depth, network_state, model_state, observation, activation,
                          tuple(evaluation[3].tolist()), evaluation)

    def _root(self, network_state: State, model_state: Any | None) -> SearchNode:
        if model_state is None:
            model_state = self.model.initial()
        self._no_counts = network_state.counts.copy()
        self._last_inputs, self._last_conversion = None, None
        self._last_counts = (None, None)
        self._trusted = self.model.trusted_inputs
        return self._node(None, None, 0, network_state, model_state, 0.0)

    def _children(self, node: SearchNode, tick: Any = None) -> list[int]:
        """Run ``node``'s tick (or take the given one) and rank its executable behaviors."""
        if tick is None:
            values, counts, truths, goals = node.evaluation
            tick = self.interpreter.spread_evaluated(node.network_state, truths, goals, counts, values)
        node.tick = tick
        executability = getattr(tick, "executability", None)
        if executability is not None:    # rule ebn: by e · a as its round tries them (may be negative)
            values = (executability * tick.activation).tolist()
            order = sorted(np.flatnonzero(tick.executable).tolist(), key=lambda k: (-values[k], k))
            return order[:self.plan_settings.breadth]
        return rank_executable(tick.activation, tick.executable, self.plan_settings.breadth,
                               self.interpreter.backend.select)

    def new_tree(self, root: SearchNode) -> SearchTree:
        return SearchTree(root=root, best=root, score_mode=self.score_mode)

    def step(self, node: SearchNode) -> tuple[int, ...]:
        """The behaviors ``node``'s step runs (`node_step`)."""
        return node_step(self.interpreter, node)

    def _predict(self, node: SearchNode, behavior: int) -> Any:
        """The model state after ``behavior``'s step from ``node``: under rule ebn the step
        of the tick's first behavior is its whole running set, predicted with all their
        outputs (`ForwardModel.predict_running`)."""
        if self.interpreter.ebn is not None:      # the other rules run one behavior a tick
            running = self.interpreter.running_set(node.tick, behavior)
            if len(running) > 1:
                return self.model.predict_running(node.model_state, running, self.controller(running))
        return self.model.predict(node.model_state, behavior, self.controller(behavior))

    def _child(self, node: SearchNode, behavior: int, model_state: Any = None) -> SearchNode:
        """``node``'s child by ``behavior`` (``model_state``: its prediction, if made already)."""
        tick = node.tick
        child = self._node(node, behavior, node.depth + 1,
                           self.interpreter.successor(node.network_state, tick, behavior),
                           self._predict(node, behavior) if model_state is None else model_state,
                           float(tick.activation[behavior]))
        node.children.append(child)
        return child

    def build(self, network_state: State, model_state: Any | None = None, root_tick: Any = None) -> SearchTree:
        """The tree from ``network_state`` and the model's current (or given) state.

        ``root_tick`` may pass the real tick of this decision when the caller has
        already run it on the same state and observation (it is reused, not rerun).
        With ``budget`` set the tree is searched best first (`bndsl.runtime.search`).
        """
        if self.plan_settings.budget > 0:
            from bndsl.runtime.search import best_first

            return best_first(self, network_state, model_state, root_tick)
        started, cpu_started = time.perf_counter(), time.process_time()
        settings = self.plan_settings
        root = self._root(network_state, model_state)
        tree = self.new_tree(root)
        table: dict[Hashable, SearchNode] | None = {} if settings.transpositions else None
        best_score: list[Any] = [None]
        all_goals = len(self.network.goals)

        def leaf(node: SearchNode, why: str) -> None:
            node.stop = why
            tree.leaves += 1
            if why == "transposition":
                return                   # ties its twin's subtree, which came first
            node.score = self.score(node)
            if best_score[0] is None or node.score > best_score[0]:
                best_score[0] = node.score
                tree.best = node

        def grow(node: SearchNode, tick: Any = None) -> None:
            tree.nodes += 1
            if all_goals and node.achieved == all_goals:
                return leaf(node, "goals")
            if node.depth >= settings.depth:
                return leaf(node, "depth")
            if table is not None:
                key = self._key(node)
                if key is not None:
                    twin = table.get(key)
                    if twin is not None:
                        node.twin = twin
                        tree.transposition_hits += 1
                        return leaf(node, "transposition")
                    table[key] = node
            ranked = self._children(node, tick)
            tree.expanded += 1
            if not ranked:
                return leaf(node, "dead_end")
            for behavior in ranked:
                grow(self._child(node, behavior))

        grow(root, root_tick)
        tree.ticks = tree.expanded - (root_tick is not None and root.tick is root_tick)
        tree.seconds = time.perf_counter() - started
        tree.cpu_seconds = time.process_time() - cpu_started
        return tree
