"""Best-first search over the behavior search tree, with a node budget (``plan { budget = N }``).

The tree is the paper's: a node's children are the ``breadth`` executable behaviors the
network ranks highest after the node's own tick, each child's network state the parent's
with that behavior committed.  What changes is the order nodes are expanded in and what
is remembered:

- nodes are expanded in order of f = g + h (g the node's depth, h a lower bound on the
  behaviors still needed), ties to the node generated first, so siblings keep the
  network's ranking and, with h = 0, the search is breadth first;
- a child whose world-model state (`ForwardModel.key`) was already generated at the same
  or a smaller depth is not built (counted in ``transposition_hits``): in a deterministic
  model its future is the earlier node's;
- at most ``budget`` nodes are expanded per decision; the search stops when a node where
  every goal holds is selected for expansion (its path is the plan) or when the budget
  is spent (the plan is the path to the best node left to expand, lowest f, then lowest
  h);
- after every search each expanded state learns h(s) = f* − g(s), f* the f of the node
  the search stopped at (Koenig and Likhachev's real-time adaptive A*).  The bounds stay
  admissible, so later decisions of the run search from better bounds and never
  re-explore what an earlier tree already showed to be far from the goals.

h starts as ceil(goals not achieved / k), k the most goals one behavior adds, when every
goal names a state proposition (only a behavior's add list can make one true); otherwise
h starts at 0.  Both are admissible and consistent (one step changes h by at most 1).
spec/planner.md section 8 gives the argument for when the plan is optimal.
"""

from __future__ import annotations

import heapq
import math
import time
from typing import Any, Hashable

from bndsl.runtime.interpreter import State

# `bndsl.runtime.planner` calls this module from `Planner.build` and hands itself in: the
# planner's node and tree types are only named here, never imported (no import cycle).


def goal_bound_divisor(planner: "Planner") -> int:
    """k of the initial bound ceil(unachieved / k), or 0 when no such bound is admissible."""
    network = planner.network
    if not network.goals or any(g.sensor is None or not network.sensors[g.sensor].is_state for g in network.goals):
        return 0
    return max((len(set(b.add_goals)) for b in network.behaviors), default=0)


def best_first(planner: "Planner", network_state: State, model_state: Any | None = None,
               root_tick: Any = None) -> "SearchTree":
    """One decision's search; `SearchTree.best` is the node whose path is the plan."""
    started, cpu_started = time.perf_counter(), time.process_time()
    budget = planner.plan_settings.budget
    model = planner.model
    goals = len(planner.network.goals)
    divisor = goal_bound_divisor(planner)
    learned = planner.learned

    def bound(node: "SearchNode", key: Hashable | None) -> float:
        base = math.ceil((goals - node.achieved) / divisor) if divisor else 0
        return max(base, learned.get(key, 0)) if key is not None else base

    root = planner._root(network_state, model_state)
    tree = planner.new_tree(root)
    tree.nodes = 1
    root_key = model.key(root.model_state)
    generated: dict[Hashable, int] = {} if root_key is None else {root_key: 0}
    frontier: list[tuple[float, float, int, "SearchNode", Hashable | None]] = []
    order = 0
    heapq.heappush(frontier, (bound(root, root_key), bound(root, root_key), order, root, root_key))
    expanded: list[tuple["SearchNode", Hashable | None]] = []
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
        ranked = planner._children(node, root_tick if node is root else None)
        tree.expanded += 1
        expanded.append((node, key))
        if not ranked:
            node.stop = "dead_end"
            if key is not None:
                learned[key] = math.inf        # a static model: nothing will ever run here
            continue
        for behavior in ranked:
            predicted = planner._predict(node, behavior)
            child_key = model.key(predicted)
            if child_key is not None:
                seen = generated.get(child_key)
                if seen is not None and seen <= node.depth + 1:
                    tree.transposition_hits += 1      # not even built: its twin stands for it
                    continue
                generated[child_key] = node.depth + 1
            child = planner._child(node, behavior, predicted)
            tree.nodes += 1
            child_h = bound(child, child_key)
            order += 1
            heapq.heappush(frontier, (child.depth + child_h, child_h, order, child, child_key))
        # An expanded node's states are its children's business now: free them (a search
        # holds tens of thousands of nodes; the path needs only behaviors and activations).
        node.tick = node.evaluation = node.network_state = node.model_state = None
    if stop_f is None:
        # Nothing left to expand and no goal: every state the tree reaches is a dead end.
        tree.best = root
        stop_f = math.inf
    for node, key in expanded:
        if key is not None and stop_f - node.depth > learned.get(key, 0):
            learned[key] = stop_f - node.depth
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
