"""Best-first search over the behavior search tree, with a node budget (``plan { budget = N }``).

The tree is the paper's: a node's children are the ``breadth`` executable behaviors the
network ranks highest after the node's own tick, each child's network state the parent's
with that behavior committed.  What changes is the order nodes are expanded in, which
ticks are run, and what is remembered:

- nodes are expanded in order of f = g + h (g the node's depth, h a lower bound on the
  behaviors still needed), ties to lower h, then to the node generated first;
- a node's tick runs only where the ranking decides which children it has: at the root
  (the decision's real tick) and where more than ``breadth`` behaviors are executable.
  Elsewhere every executable behavior is a child whatever the activations, and siblings
  are ordered by the root tick's ranking.  A tick needs the node's network state, which
  needs its ancestors' ticks: those run on demand, once (``resolve``), and so does any
  a_ij read from the tree later (a trace, `bnc plan`);
- executability and goals come from the model's state without a tick: from bits when the
  model is a STRIPS problem (`runtime.strips`), else from the observation's sensor truths;
- a child whose world-model state (`ForwardModel.key`) was already generated at the same
  or a smaller depth is not built (counted in ``transposition_hits``); one reached at a
  smaller depth is built again (re-opened), which keeps the search optimal with a bound
  that is admissible but not consistent;
- at most ``budget`` nodes are expanded per decision; the search stops when a node where
  every goal holds is selected for expansion (its path is the plan) or when the budget
  is spent (the plan is the path to the best node left to expand, lowest f, then lowest
  h);
- after every search each expanded state learns h(s) = f* − g(s), f* the f of the node
  the search stopped at (Koenig and Likhachev's real-time adaptive A*), so later
  decisions of the run search from better bounds.

h is the largest of: ceil(goals not achieved / k), k the most goals one behavior adds,
when every goal names a state proposition; on a STRIPS problem, the number of disjoint
action landmarks (`StripsProblem.bound`); what earlier searches learned.  Each is
admissible.  spec/planner.md section 8 gives the argument for when the plan is optimal.
"""

from __future__ import annotations

import heapq
import math
import time
from typing import Any, Hashable

import numpy as np

from bndsl.runtime.interpreter import State
from bndsl.runtime.selection import rank
from bndsl.runtime.strips import StripsProblem

# `bndsl.runtime.planner` calls this module from `Planner.build` and hands itself in: the
# planner's node and tree types are only named here, never imported (no import cycle).


def goal_bound_divisor(planner: "Planner") -> int:
    """k of the initial bound ceil(unachieved / k), or 0 when no such bound is admissible
    (under rule ebn a step may run several behaviors at once)."""
    network = planner.network
    if planner.interpreter.ebn is not None:
        return 0
    if not network.goals or any(g.sensor is None or not network.sensors[g.sensor].is_state for g in network.goals):
        return 0
    return max((len(set(b.add_goals)) for b in network.behaviors), default=0)


class _Facts:
    """What the search reads of a model state without the network's tick: the executable
    behaviors, the goals achieved and the initial bound.  From bits when the model is a
    STRIPS problem (`runtime.strips`), else from the observation through the interpreter
    (its sensor truths and goals, and `Topology.executable` on those truths); a STRIPS
    network searched through the counting model gets the same landmark bound from the
    observed counts, so both models build the same tree."""

    def __init__(self, planner: "Planner"):
        self.planner = planner
        self.strips = getattr(planner.model, "strips", None)
        # landmarks count one behavior per step: not a bound where a step runs a set (ebn)
        self.landmarks = None if planner.interpreter.ebn is not None else self.strips or StripsProblem.of(planner.network)
        self.divisor = goal_bound_divisor(planner)
        self.goals = len(planner.network.goals)

    def read(self, node: "SearchNode") -> list[int]:
        """``node``'s executable behaviors in declaration order (keeping the evaluation on
        a node without bits)."""
        if self.strips is not None:
            return self.strips.executable(node.model_state)
        planner = self.planner
        if node.evaluation is None:
            node.evaluation = planner._evaluate(planner.model.observe(node.model_state))
        return np.flatnonzero(planner.interpreter.executable(node.evaluation[2])).tolist()

    def achieved(self, model_state: Any) -> tuple[int, tuple | None]:
        """The goals achieved in ``model_state`` and the evaluation it took (None from bits)."""
        if self.strips is not None:
            return self.strips.achieved(model_state), None
        planner = self.planner
        evaluation = planner._evaluate(planner.model.observe(model_state))
        return evaluation[3].tolist().count(0.0), evaluation

    def bound(self, model_state: Any, achieved: int, evaluation: tuple | None) -> float:
        base = math.ceil((self.goals - achieved) / self.divisor) if self.divisor else 0
        if self.strips is not None and self.landmarks is not None:
            return max(base, self.strips.bound(model_state))
        if self.landmarks is not None and evaluation is not None:
            return max(base, self.landmarks.bound(self.landmarks.bits(evaluation[1].tolist())))
        return base


def best_first(planner: "Planner", network_state: State, model_state: Any | None = None,
               root_tick: Any = None) -> "SearchTree":
    """One decision's search; `SearchTree.best` is the node whose path is the plan."""
    started, cpu_started = time.perf_counter(), time.process_time()
    budget = planner.plan_settings.budget
    breadth = planner.plan_settings.breadth
    model = planner.model
    interpreter = planner.interpreter
    goals = len(planner.network.goals)
    facts = _Facts(planner)
    strips = facts.strips
    learned = planner.learned
    running_sets = interpreter.ebn is not None
    """Rule ebn: every expanded node runs its tick, whose running set is its first child's step."""

    def resolve(node: "SearchNode"):
        """``node``'s tick, running the ticks of the ancestors it needs first (each once)."""
        chain = []
        while node.network_state is None:
            chain.append(node)
            node = node.parent
        chain.reverse()
        for below in chain:
            above = below.parent
            tick = above.tick if above.tick is not None else run_tick(above)
            below.network_state = interpreter.successor(above.network_state, tick, below.behavior)
            node = below
        return node.tick if node.tick is not None else run_tick(node)

    def run_tick(node: "SearchNode"):
        if node.evaluation is None:
            node.evaluation = planner._evaluate(model.observe(node.model_state))
        values, counts, truths, goal_values = node.evaluation
        node.tick = interpreter.spread_evaluated(node.network_state, truths, goal_values, counts, values)
        tree.ticks += 1
        return node.tick

    root = planner._root(network_state, model_state)
    node_type = type(root)
    tree = planner.new_tree(root)
    tree.nodes = 1
    if root_tick is None:
        root_tick = run_tick(root)
    root_ranked = planner._children(root, root_tick)
    names = list(range(len(planner.network.behaviors)))
    # Siblings whose parent ran no tick are ordered by the network's ranking at the decision.
    position = {b: i for i, b in enumerate(rank(names, root.tick.activation.tolist(), len(names),
                                                interpreter.backend.select))}
    root_key = model.key(root.model_state)
    generated: dict[Hashable, int] = {} if root_key is None else {root_key: 0}

    def bound(model_state: Any, achieved: int, evaluation: tuple | None, key: Hashable | None) -> float:
        base = facts.bound(model_state, achieved, evaluation)
        return max(base, learned.get(key, 0)) if key is not None else base

    root_h = bound(root.model_state, root.achieved, root.evaluation, root_key)
    frontier: list[tuple[float, float, int, "SearchNode", Hashable | None]] = [(root_h, root_h, 0, root, root_key)]
    order = 0
    expanded: list[tuple[int, Hashable | None]] = []
    stop_f: float | None = None
    while frontier:
        f, h, _, node, key = frontier[0]
        if goals and node.achieved == goals:
            node.stop = "goals"
            tree.best, stop_f = node, f
            break
        if tree.expanded >= budget or math.isinf(f):
            tree.best, stop_f = node, f
            break
        heapq.heappop(frontier)
        if key is not None and generated[key] < node.depth:
            continue                                   # reached again by a shorter path since
        executable = facts.read(node)
        if node is root:
            ranked = root_ranked
        elif len(executable) > breadth or running_sets:
            # under rule ebn the tick also says what the first child's step runs
            # The ranking decides which behaviors become children: the node's own tick.
            ranked = planner._children(node, resolve(node))
        else:
            ranked = sorted(executable, key=position.__getitem__)
        tree.expanded += 1
        expanded.append((node.depth, key))
        if not ranked:
            node.stop = "dead_end"
            if key is not None:
                learned[key] = math.inf        # a static model: nothing will ever run here
            continue
        depth = node.depth + 1
        state = node.model_state
        for behavior in ranked:
            if running_sets:
                predicted = planner._predict(node, behavior)
            else:
                predicted = model.predict(state, behavior, None if strips is not None else planner.controller(behavior))
            child_key = model.key(predicted)
            if child_key is not None:
                seen = generated.get(child_key)
                if seen is not None and seen <= depth:
                    tree.transposition_hits += 1      # not even built: its twin stands for it
                    continue
                generated[child_key] = depth
            achieved, evaluation = facts.achieved(predicted)
            child = node_type(node, behavior, depth, None, predicted, None, None, (), evaluation,
                               achieved=achieved, resolve=resolve)
            node.children.append(child)
            tree.nodes += 1
            child_h = bound(predicted, achieved, evaluation, child_key)
            order += 1
            heapq.heappush(frontier, (depth + child_h, child_h, order, child, child_key))
        # An expanded node's evaluation has served its children; a later tick re-observes it.
        if node is not root:
            node.evaluation = None
    if stop_f is None:
        # Nothing left to expand and no goal: every state the tree reaches is a dead end.
        tree.best = root
        stop_f = math.inf
    for depth, key in expanded:
        if key is not None and stop_f - depth > learned.get(key, 0):
            learned[key] = stop_f - depth
    for node in _leaves(root):
        node.stop = node.stop or "frontier"
        tree.leaves += 1
    tree.seconds = time.perf_counter() - started
    tree.cpu_seconds = time.process_time() - cpu_started
    return tree


def _leaves(root: "SearchNode"):
    stack = [root]
    while stack:
        node = stack.pop()
        if node.children:
            stack.extend(node.children)
        else:
            yield node
