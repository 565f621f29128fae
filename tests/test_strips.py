"""The bitset view of STRIPS networks (`runtime.strips`) against the interpreter, its
landmark bound against breadth-first distances computed here, and the best-first
search's lazy ticks against ticks replayed from the root."""

from __future__ import annotations

import dataclasses
import math
from collections import deque

import numpy as np
from hypothesis import given, settings, strategies as st

from bndsl import loads
from bndsl.runtime.interpreter import Interpreter
from bndsl.runtime.planner import Planner, rank_executable
from bndsl.runtime.strips import StripsProblem
from bndsl.runtime.worlds.symbolic import StripsModel, SymbolicModel, symbolic_model
from planner_networks import symbolic_networks
from test_search import instance


def strips_network(network):
    return dataclasses.replace(network, params=dataclasses.replace(network.params, state="strips"),
                               init=tuple(min(c, 1) for c in network.init))


def distances(network) -> dict[frozenset, int]:
    """Behaviors still needed from every state to all goals, by breadth-first search
    backwards over the sets of true propositions (every state of ``network``)."""
    n = len(network.sensors)
    states = [frozenset(i for i in range(n) if s >> i & 1) for s in range(2 ** n)]
    goal = {g.sensor for g in network.goals}

    def after(state, b):
        if not set(b.pre) <= state:
            return None
        return frozenset((state - set(b.del_sensors)) | set(b.add_sensors))

    into: dict[frozenset, list[frozenset]] = {s: [] for s in states}
    for s in states:
        for b in network.behaviors:
            t = after(s, b)
            if t is not None:
                into[t].append(s)
    found = {s: 0 for s in states if goal <= s}
    queue = deque(found)
    while queue:
        s = queue.popleft()
        for earlier in into[s]:
            if earlier not in found:
                found[earlier] = found[s] + 1
                queue.append(earlier)
    return found


@settings(max_examples=60, deadline=None, derandomize=True)
@given(symbolic_networks())
def test_bits_agree_with_the_interpreter_and_the_bound_is_admissible(generated):
    network = strips_network(generated)
    strips = StripsProblem.of(network)
    assert strips is not None
    interpreter = Interpreter(network)
    distance = distances(network)
    n = len(network.sensors)
    start = interpreter.initial_state()
    for bits in range(2 ** n):
        counts = np.array(strips.counts(bits), dtype=np.int64)
        tick = interpreter.spread(start, {}, counts)          # a real tick's executability and goals
        executable, goals = np.flatnonzero(tick.executable).tolist(), tick.goals
        assert strips.executable(bits) == executable
        assert strips.achieved(bits) == goals.tolist().count(0.0)
        for behavior in executable:
            assert strips.bits(interpreter.apply_effects(counts, behavior)) == strips.successor(bits, behavior)
        state = frozenset(i for i in range(n) if bits >> i & 1)
        bound = strips.bound(bits)
        if state in distance:
            assert bound <= distance[state]
        else:
            assert bound >= 0            # unreachable goals: any bound is admissible, ∞ included
        if math.isinf(bound):
            assert state not in distance


def test_only_strips_networks_get_bits(tmp_path):
    _, _, _, network = instance(tmp_path, 3, 4, 2000)
    interpreter = Interpreter(network)
    assert isinstance(symbolic_model(interpreter, network.init), StripsModel)
    counting = dataclasses.replace(network, params=dataclasses.replace(network.params, state="counts"))
    assert StripsProblem.of(counting) is None
    assert isinstance(symbolic_model(Interpreter(counting), counting.init), SymbolicModel)
    two = tuple(2 if i == 0 else c for i, c in enumerate(network.init))
    assert isinstance(symbolic_model(interpreter, two), SymbolicModel)


def test_the_fixed_depth_tree_is_the_same_on_bits_and_on_counts(tmp_path):
    _, _, _, network = instance(tmp_path, 3, 11, 2000)
    network = dataclasses.replace(network, plan=dataclasses.replace(network.plan, budget=0, breadth=3, depth=4))
    interpreter = Interpreter(network)
    trees = [Planner(interpreter, model, network.plan).build(interpreter.initial_state())
             for model in (SymbolicModel(interpreter, network.init), symbolic_model(interpreter, network.init))]
    assert trees[0].sequence == trees[1].sequence and trees[0].nodes == trees[1].nodes
    assert [n.activation for n in trees[0].best.path()] == [n.activation for n in trees[1].best.path()]


def test_lazy_ticks_are_the_ticks_replayed_from_the_root(tmp_path):
    """With breadth 2 most nodes have more executable behaviors than children, so their
    tick ranks them; every such node's children must be its own tick's top two, and every
    activation read from the tree the one its parent's replayed tick gives."""
    _, _, _, network = instance(tmp_path, 5, 3, 2000)
    network = dataclasses.replace(network, plan=dataclasses.replace(network.plan, breadth=2))
    interpreter = Interpreter(network)
    model = symbolic_model(interpreter, network.init)
    tree = Planner(interpreter, model, network.plan).build(interpreter.initial_state())
    assert tree.best.stop == "goals" and tree.ticks > 1
    checked = ranked_by_own_tick = 0
    stack = [(tree.root, interpreter.initial_state())]
    while stack and checked < 60:
        node, state = stack.pop()
        counts = model.observe(node.model_state).counts
        tick = interpreter.spread(state, {}, counts)
        executable = np.flatnonzero(tick.executable).tolist()
        kept = [child.behavior for child in node.children]
        if node.children and (node.parent is None or len(executable) > 2):
            ranked = rank_executable(tick.activation, tick.executable, 2)
            assert kept == [b for b in ranked if b in kept]     # duplicates are left out, in order
            ranked_by_own_tick += 1
        elif node.children:
            assert set(kept) <= set(executable)
        for child in node.children:
            assert child.activation == float(tick.activation[child.behavior])
            stack.append((child, interpreter.successor(state, tick, child.behavior)))
        checked += 1
    assert ranked_by_own_tick >= 10 and checked == min(60, tree.nodes)


def test_the_best_first_tree_is_the_same_on_bits_and_on_counts(tmp_path):
    """The bitset model is the fast door to the same search: the counting model of the
    same STRIPS network (observed, evaluated by the interpreter) builds the same tree."""
    for n, seed in ((4, 7), (5, 3)):
        _, _, _, network = instance(tmp_path, n, seed, 2000)
        interpreter = Interpreter(network)
        trees = [Planner(interpreter, model, network.plan).build(interpreter.initial_state())
                 for model in (SymbolicModel(interpreter, network.init), symbolic_model(interpreter, network.init))]
        counted, bits = ((t.sequence, t.nodes, t.expanded, t.transposition_hits, t.leaves) for t in trees)
        assert counted == bits and trees[1].best.stop == "goals"
        assert [n.activation for n in trees[0].best.path()] == [n.activation for n in trees[1].best.path()]
