"""Runs in symbolic worlds, with and without planning: the examples' acceptance items."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from bndsl import ir
from planner_networks import SYMBOLIC_EXAMPLES, example, plan_settings, symbolic_network, symbolic_networks
from bndsl.runtime.interpreter import Interpreter
from bndsl.runtime.runner import run
from bndsl.runtime.worlds import WORLDS, create_world
from bndsl.runtime.worlds.symbolic import SearchBoundExceeded, SymbolicModel, SymbolicWorld, shortest_plan


def run_example(name: str, planning: bool, **plan_changes) -> tuple[ir.Network, object]:
    network = example(name)
    plan = dataclasses.replace(network.plan or ir.Plan(), **plan_changes)
    return network, run(network, SymbolicWorld(network), planning=planning, plan=plan, max_ticks=200)


# --- the symbolic world -----------------------------------------------------------------------


def test_symbolic_world_is_registered_and_refuses_inputs():
    assert "symbolic" in WORLDS
    world = create_world("symbolic", example("chain"))
    assert isinstance(world.world, SymbolicWorld) and world.static
    with pytest.raises(ValueError, match=r"khepera.bn:\d+:\d+: input `ir` is not supplied by world `symbolic` \(its inputs: none\)"):
        create_world("symbolic", example("khepera"))
    with pytest.raises(ValueError, match="has no option `layout` \\(options: none\\)"):
        create_world("symbolic", example("chain"), {"layout": "maze"})


def test_two_hands_are_a_count_of_two():
    network = example("two_handed_robot")
    world = SymbolicWorld(network)
    world.reset(0)
    hands = network.sensor_index("hand_is_empty")
    assert world.observe().counts[hands] == 2
    world.act({}, network.behavior_index("pick_up_sander"))
    world.act({}, network.behavior_index("pick_up_board"))
    assert world.observe().counts[hands] == 0
    interpreter = Interpreter(network)
    truths, _ = interpreter.evaluate((), np.array(world.observe().counts))
    assert not interpreter.topology.executable(truths)[network.behavior_index("pick_up_sprayer")]
    world.act({}, network.behavior_index("put_down_board"))
    assert world.observe().counts[hands] == 1
    world.reset(0)
    assert world.observe().counts == network.init


def test_symbolic_model_predicts_without_touching_its_argument():
    network = example("two_handed_robot")
    interpreter = Interpreter(network)
    model = SymbolicModel(interpreter, network.init)
    root = model.initial()
    child = model.predict(root, network.behavior_index("pick_up_sander"), lambda inputs: {})
    assert root == network.init and child != root
    assert model.observe(child).counts == child and model.key(child) == child
    assert not model.predicts_inputs


@pytest.mark.parametrize("name, length", [("chain", 3), ("two_handed_robot", 6), ("blocks_world", 3),
                                          ("khepera_symbolic", 2)])
def test_breadth_first_baseline_finds_the_known_optimum(name, length):
    network = example(name)
    interpreter = Interpreter(network)
    best = shortest_plan(interpreter, network.init)
    assert best is not None and len(best) == length
    world = SymbolicWorld(network)
    for behavior in best:                     # the plan really works in the world
        truths, _ = interpreter.evaluate((), np.array(world.observe().counts))
        assert interpreter.topology.executable(truths)[behavior]
        world.act({}, behavior)
    assert not interpreter.evaluate((), np.array(world.observe().counts))[1].any()


def test_breadth_first_baseline_says_none_when_unreachable():
    finite = symbolic_network(2, [((0,), (0,), (0,))], (1,), (1, 0))      # nobody adds p1
    assert shortest_plan(Interpreter(finite), finite.init) is None
    growing = symbolic_network(2, [((0,), (0,), ())], (1,), (1, 0))       # p0's count grows forever
    with pytest.raises(SearchBoundExceeded, match="bound of 500 states"):
        shortest_plan(Interpreter(growing), growing.init, max_states=500)


def test_an_optimum_cut_off_by_the_bound_says_so_and_is_not_reported_as_no_plan():
    """A world whose counts grow without end: the optimum is unknown, not absent."""
    growing = symbolic_network(2, [((0,), (0,), ())], (1,), (1, 0))
    found = SymbolicWorld(growing).optimum()
    assert found["optimum"] is None and found["optimum_unknown"].startswith("not computed")


# --- the examples ----------------------------------------------------------------------------


def test_chain_runs_the_chain_with_and_without_planning():
    for planning in (False, True):
        _, record = run_example("chain", planning)
        assert record.sequence == ["first", "second", "third"]
        assert record.achieved and record.stop == "goals"


def test_two_handed_robot_sands_before_it_paints_and_plans_the_optimum():
    network, alone = run_example("two_handed_robot", False)
    _, planned = run_example("two_handed_robot", True)
    for record in (alone, planned):
        assert record.achieved and record.goals == {"board_sanded": 0.0, "self_painted": 0.0}
        assert record.sequence.index("spray_paint_self") > max(
            i for i, name in enumerate(record.sequence) if name.startswith("sand_board"))
    assert planned.selections < alone.selections
    assert (alone.selections, planned.selections) == (7, 6)
    assert planned.selections == len(shortest_plan(Interpreter(network), network.init))


def test_planning_is_never_worse_on_the_examples_and_better_on_one():
    better = []
    for name in SYMBOLIC_EXAMPLES:
        _, alone = run_example(name, False)
        _, planned = run_example(name, True)
        assert planned.achieved
        assert not alone.achieved or planned.selections <= alone.selections, name
        better.append(not alone.achieved or planned.selections < alone.selections)
    assert any(better)


def test_paper_score_lets_activation_swamp_the_goals_on_the_robot():
    """The finding of spec/planner.md: with f_goal + a_max the robot paints itself first."""
    _, record = run_example("two_handed_robot", True, score="paper", breadth=2, depth=6)
    painted = record.sequence.index("spray_paint_self")
    assert not any(name.startswith("sand_board") for name in record.sequence[:painted])
    assert not record.achieved


def test_execute_first_replans_every_tick():
    _, record = run_example("two_handed_robot", True, execute="first")
    assert record.achieved and record.planning.decisions == record.ticks
    _, sequence = run_example("two_handed_robot", True, execute="sequence")
    assert sequence.planning.decisions == 1 and sequence.planning.replans == 0


class SlipperyWorld(SymbolicWorld):
    """The first attempt of ``slip`` has no effect: the model's plan breaks once."""

    def __init__(self, network, slip: str):
        super().__init__(network)
        self.slip = network.behavior_index(slip)
        self.slipped = False

    def reset(self, seed):
        super().reset(seed)
        self.slipped = False

    def act(self, outputs, selected):
        if selected == self.slip and not self.slipped:
            self.slipped = True
            return
        super().act(outputs, selected)


def test_a_planned_behavior_that_is_not_executable_triggers_a_new_plan():
    network = example("chain")
    record = run(network, SlipperyWorld(network, "first"), planning=True)
    assert record.achieved
    assert record.sequence == ["first", "first", "second", "third"]
    assert record.planning.replans == 1 and record.planning.decisions == 2
    stats = record.planning.as_json()
    assert stats["nodes"] == record.planning.nodes > 0 and stats["ms_per_decision"] >= 0


def test_until_and_max_ticks_and_stuck_stop_reasons():
    network = example("two_handed_robot")
    record = run(network, SymbolicWorld(network), until=network.behavior_index("pick_up_board"))
    assert record.stop == "until" and record.achieved and record.sequence[-1] == "pick_up_board"
    record = run(network, SymbolicWorld(network), max_ticks=2)
    assert record.stop == "max_ticks" and not record.achieved and record.ticks == 2
    stuck = symbolic_network(2, [((0,), (), (0,))], (1,), (1, 0))       # b0 uses up p0, then nothing
    record = run(stuck, SymbolicWorld(stuck))
    assert record.stop == "stuck" and record.sequence == ["b0"] and record.goals == {"p1": 1.0}


def test_runs_are_deterministic():
    first = run_example("blocks_world", True)[1]
    again = run_example("blocks_world", True)[1]
    assert (first.sequence, first.ticks, first.goals) == (again.sequence, again.ticks, again.goals)



class TwoTickModel(SymbolicModel):
    """A symbolic model whose plan steps last two real ticks (as Khepera's last K)."""

    ticks_per_step = 2


class TwoTickWorld(SymbolicWorld):
    def forward_model(self):
        return TwoTickModel(self.interpreter, self.counts)


def test_each_planned_behavior_is_held_for_the_models_ticks_per_step():
    network = symbolic_network(3, [((0,), (1,), ()), ((1,), (2,), ())], (2,), (1, 0, 0))
    record = run(network, TwoTickWorld(network), planning=True)
    assert record.sequence == ["b0", "b0", "b1"] and record.achieved
    assert record.planning.decisions == 1 and record.planning.replans == 0
    chain = example("chain")                      # `first` deletes its own precondition
    record = run(chain, TwoTickWorld(chain), planning=True)
    assert record.achieved and record.planning.replans >= 1


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(symbolic_networks(), plan_settings, st.booleans())
def test_no_run_beats_the_breadth_first_optimum(network, plan, planning):
    """The baseline is a lower bound: every run that reaches the goals takes at least as many
    selections, and none reaches goals the search proved unreachable.  (The search may give
    up after 50,000 states, but not before depth 6 with at most 5 behaviors: 5^0 + ... + 5^5
    < 50,000.)"""
    try:
        best, bounded = shortest_plan(Interpreter(network), network.init), False
    except SearchBoundExceeded:
        best, bounded = None, True
    record = run(network, SymbolicWorld(network), planning=planning, plan=plan, max_ticks=30)
    if record.achieved:
        if bounded:
            assert record.selections > 6
        else:
            assert best is not None and record.selections >= len(best)
