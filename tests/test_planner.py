"""The behavior search tree: shape, executability, scoring, transpositions (issue 4)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from bndsl import ir
from planner_networks import SYMBOLIC_EXAMPLES, example, plan_settings, symbolic_network, symbolic_networks
from bndsl.runtime.forward_model import ForwardModel, Observation
from bndsl.runtime.interpreter import Interpreter
from bndsl.runtime.planner import Planner, SearchNode, SearchTree, rank_executable, score_mode
from bndsl.runtime.worlds.symbolic import SymbolicModel

FAST = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def build(network: ir.Network, plan: ir.Plan, counts=None) -> tuple[Interpreter, Planner, SearchTree]:
    interpreter = Interpreter(network)
    model = SymbolicModel(interpreter, tuple(network.init) if counts is None else counts)
    planner = Planner(interpreter, model, plan)
    return interpreter, planner, planner.build(interpreter.initial_state())


def nodes(tree: SearchTree) -> list[SearchNode]:
    """Every node, depth first, children best first (the order leaves compete in)."""
    out: list[SearchNode] = []
    stack = [tree.root]
    while stack:
        node = stack.pop()
        out.append(node)
        stack.extend(reversed(node.children))
    return out


def leaves(tree: SearchTree) -> list[SearchNode]:
    return [n for n in nodes(tree) if not n.children]


# --- shape and executability ---------------------------------------------------------------


@FAST
@given(symbolic_networks(), plan_settings)
def test_tree_has_at_most_breadth_to_the_depth_leaves(network, plan):
    _, _, tree = build(network, plan)
    found = leaves(tree)
    assert len(found) == tree.leaves
    assert len(found) <= plan.breadth ** plan.depth
    assert all(len(n.children) <= plan.breadth for n in nodes(tree))
    assert all(n.depth <= plan.depth for n in found)


@FAST
@given(symbolic_networks(), plan_settings)
def test_every_path_is_executable_in_its_predicted_states(network, plan):
    interpreter, _, tree = build(network, plan)
    for leaf in leaves(tree):
        counts = np.array(network.init, dtype=np.int64)
        for node in leaf.path():
            truths, _ = interpreter.evaluate((), counts)
            assert interpreter.topology.executable(truths)[node.behavior]
            counts = interpreter.apply_effects(counts, node.behavior)
            assert tuple(counts.tolist()) == node.model_state


@FAST
@given(symbolic_networks(), plan_settings)
def test_children_are_the_most_active_executable_behaviors_best_first(network, plan):
    _, _, tree = build(network, plan)
    for node in nodes(tree):
        if node.tick is None:
            continue
        chosen = [c.behavior for c in node.children]
        assert chosen == rank_executable(node.tick.activation, node.tick.executable, plan.breadth)
        executable = np.flatnonzero(node.tick.executable).tolist()
        assert len(chosen) == min(plan.breadth, len(executable))
        others = [b for b in executable if b not in chosen]
        for b in chosen:
            assert all(node.tick.activation[b] >= node.tick.activation[o] * (1 - 1e-9) for o in others)
        if node.tick.winner is not None:
            assert chosen[0] == node.tick.winner


@FAST
@given(symbolic_networks(), plan_settings)
def test_expansion_stops_exactly_at_depth_dead_ends_and_goals(network, plan):
    _, _, tree = build(network, dataclasses.replace(plan, transpositions=False))
    for node in nodes(tree):
        all_goals = not any(node.goals)
        if node.children:
            assert node.depth < plan.depth and not all_goals
        elif all_goals:
            assert node.stop == "goals"
        elif node.depth == plan.depth:
            assert node.stop == "depth"
        else:
            assert node.stop == "dead_end" and not node.tick.executable.any()


# --- scores -----------------------------------------------------------------------------


@FAST
@given(symbolic_networks(), plan_settings)
def test_chosen_leaf_maximizes_the_score_and_ties_go_to_the_first(network, plan):
    _, planner, tree = build(network, dataclasses.replace(plan, transpositions=False))
    scored = leaves(tree)
    best = max(planner.score(n) for n in scored)
    assert tree.best.score == best
    assert tree.best is next(n for n in scored if planner.score(n) == best)
    assert tree.sequence == tuple(n.behavior for n in tree.best.path())


def test_lexicographic_score_prefers_goals_then_short_paths_then_activation():
    network = example("two_handed_robot")
    _, planner, tree = build(network, ir.Plan(breadth=2, depth=6))
    assert planner.score_mode == "default"
    assert tree.best.achieved == 2 and len(tree.sequence) == 6
    for leaf in leaves(tree):
        assert leaf.score <= tree.best.score
    # hand-made leaves: one more goal beats any activation; a shorter path beats activation
    root = tree.root

    def leaf(achieved: int, depth: int, activation: float) -> SearchNode:
        goals = tuple(0.0 if i < achieved else 1.0 for i in range(2))
        return SearchNode(root, 0, depth, root.network_state, root.model_state, root.observation, activation, goals)

    assert planner.score(leaf(1, 6, 0.0)) > planner.score(leaf(0, 2, 1e6))
    assert planner.score(leaf(2, 4, 0.0)) > planner.score(leaf(2, 5, 1e6))
    assert planner.score(leaf(1, 6, 2.0)) > planner.score(leaf(1, 6, 1.0))


def test_paper_score_is_goal_count_plus_leaf_activation():
    network = example("two_handed_robot")
    _, planner, tree = build(network, ir.Plan(breadth=2, depth=4, score="paper"))
    assert planner.score_mode == "paper"
    for leaf in leaves(tree):
        assert leaf.score == leaf.achieved + leaf.activation


class LineWorldModel(ForwardModel):
    """A model that predicts an input: ``x`` moves by each behavior's step."""

    predicts_inputs = True

    def __init__(self, steps: dict[int, float]):
        self.steps = steps

    def initial(self):
        return 0.0

    def predict(self, state, behavior, controller):
        outputs = controller({"x": state})
        return state + self.steps[behavior] + outputs["speed"]

    def observe(self, state):
        return Observation({"x": state}, ())

    def key(self, state):
        return state


def line_network(score) -> ir.Network:
    x = ir.InputRef(0, ir.REAL_T)
    always = ir.Sensor("always", ir.Binary(">", x, ir.Const(-1e9, ir.REAL_T), ir.BOOL_T))
    goal = ir.Goal("far", ir.Binary("<", x, ir.Const(1e9, ir.REAL_T), ir.BOOL_T), None)
    behaviors = tuple(ir.Behavior(name, (0,), (), (), (0,) if name == "forward" else (), (), ())
                      for name in ("forward", "back", "stay"))
    return ir.Network("line", "<line>", ir.Params(), ir.Plan(breadth=3, depth=3, score=score),
                      (ir.Input("x", ir.REAL_T),), (ir.Output("speed", ir.REAL_T, 0.0),),
                      (always,), (goal,), behaviors, (0,), (0,))


def test_score_expression_ranks_leaves_when_the_model_predicts_inputs():
    x = ir.InputRef(0, ir.REAL_T)
    network = line_network(ir.Unary("-", x, ir.REAL_T))     # the most negative x wins
    interpreter = Interpreter(network)
    model = LineWorldModel({0: 1.0, 1: -1.0, 2: 0.0})
    planner = Planner(interpreter, model, network.plan)
    assert planner.score_mode == "expression"
    tree = planner.build(interpreter.initial_state())
    assert tree.sequence == (1, 1, 1)
    assert tree.best.score == 3.0
    # the same expression against a model that does not predict inputs is not used
    model.predicts_inputs = False
    assert score_mode(network.plan, model) == "default"


# --- transpositions -----------------------------------------------------------------------


@FAST
@given(symbolic_networks(), plan_settings)
def test_transposition_table_changes_nothing_but_the_node_count(network, plan):
    _, _, plain = build(network, dataclasses.replace(plan, transpositions=False))
    _, _, shared = build(network, dataclasses.replace(plan, transpositions=True))
    assert shared.sequence == plain.sequence
    assert shared.best.score == plain.best.score
    assert shared.nodes <= plain.nodes and shared.expanded <= plain.expanded
    assert plain.transposition_hits == 0
    assert (shared.nodes < plain.nodes) == (shared.transposition_hits > 0)


def test_transpositions_do_occur_and_save_nodes():
    # Two behaviors without preconditions or goal links keep every activation at 0, so
    # b0,b1 and b1,b1 (and more) reach the same network and world state.
    network = symbolic_network(2, [((), (0,), ()), ((), (), (0,))], (1,), (0, 0))
    for depth in (3, 5):
        _, _, plain = build(network, ir.Plan(breadth=2, depth=depth, transpositions=False))
        _, _, shared = build(network, ir.Plan(breadth=2, depth=depth, transpositions=True))
        assert plain.nodes == 2 ** (depth + 1) - 1
        assert shared.transposition_hits > 0 and shared.nodes < plain.nodes
        assert shared.sequence == plain.sequence


# --- the examples -----------------------------------------------------------------------------


def test_chain_plan_is_the_chain():
    network = example("chain")
    _, _, tree = build(network, network.plan)
    assert [network.behaviors[b].name for b in tree.sequence] == ["first", "second", "third"]
    assert tree.best.stop == "goals"


@pytest.mark.parametrize("name", SYMBOLIC_EXAMPLES)
def test_example_trees_respect_breadth_and_depth(name):
    network = example(name)
    _, _, tree = build(network, network.plan)
    assert tree.leaves <= network.plan.breadth ** network.plan.depth
    assert tree.nodes >= 1 and tree.seconds >= 0.0


def test_planner_rejects_empty_settings():
    network = example("chain")
    interpreter = Interpreter(network)
    with pytest.raises(ValueError):
        Planner(interpreter, SymbolicModel(interpreter, network.init), ir.Plan(breadth=0))


@settings(max_examples=20, deadline=None)
@given(st.integers(1, 4), st.integers(1, 6))
def test_root_with_goals_already_achieved_plans_nothing(breadth, depth):
    network = example("chain")
    finished = tuple(1 if s.name == "finished" else 0 for s in network.sensors)
    _, _, tree = build(network, ir.Plan(breadth=breadth, depth=depth), finished)
    assert tree.sequence == () and tree.root.stop == "goals" and tree.nodes == 1


@FAST
@given(symbolic_networks(), plan_settings)
def test_node_ticks_equal_the_interpreters_own_spread(network, plan):
    """The planner evaluates each node once and spreads from that evaluation; the result
    must be exactly `Interpreter.spread` on the node's observation."""
    interpreter, _, tree = build(network, plan)
    for node in nodes(tree):
        if node.tick is None:
            continue
        again = interpreter.spread(node.network_state, node.observation.inputs, node.observation.counts)
        assert again.activation.tobytes() == node.tick.activation.tobytes()
        assert (again.winner, again.rounds, again.theta) == (node.tick.winner, node.tick.rounds, node.tick.theta)


def test_fixed_inputs_and_named_state_propositions_evaluate_like_spread():
    network = example("khepera")
    inputs = {"ir": [800.0] + [0.0] * 7, "light": [480.0] * 8, "battery": 300.0, "light_dist": 900.0,
              "in_area": False}
    interpreter = Interpreter(network)
    planner = Planner(interpreter, SymbolicModel(interpreter, network.init, inputs), ir.Plan(breadth=2, depth=3))
    tree = planner.build(interpreter.initial_state())
    for node in nodes(tree):
        if node.tick is not None:
            again = interpreter.spread(node.network_state, inputs, node.observation.counts)
            assert again.activation.tobytes() == node.tick.activation.tobytes()
