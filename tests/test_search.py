"""Best-first search over the behavior search tree (`plan { budget = N }`), against an
independent STRIPS simulator and breadth-first optimum written here; and the fixed-depth
tree, which stays the default, unchanged on the examples."""

from __future__ import annotations

import dataclasses
import random
from collections import deque

from hypothesis import given, settings, strategies as st

from bndsl import load, loads
from bndsl.pddl_import import import_pddl
from bndsl.runtime.interpreter import Interpreter
from bndsl.runtime.planner import Planner
from bndsl.runtime.runner import run
from bndsl.runtime.worlds.symbolic import SymbolicModel, SymbolicWorld
from planner_networks import EXAMPLES
from test_pddl_import import BLOCKS

# The default planner (no budget) on the examples: sequence, trees, nodes, expansions.
FIXED_DEPTH = {
    "chain": (["first", "second", "third"], 1, 4, 3),
    "two_handed_robot": (["pick_up_board", "pick_up_sander", "sand_board_in_hand", "place_board_in_vise",
                          "pick_up_sprayer", "spray_paint_self"], 1, 127, 63),
    "blocks_world": (["unstack_a_from_c", "stack_b_on_c", "stack_a_on_b"], 1, 116, 55),
    "khepera_symbolic": (["go_straight", "recharge_battery"], 1, 16, 8),
}


def test_the_default_is_the_fixed_depth_tree_unchanged():
    for name, (sequence, decisions, nodes, expanded) in FIXED_DEPTH.items():
        network = load(EXAMPLES / f"{name}.bn")
        assert (network.plan.budget if network.plan else 0) == 0
        record = run(network, SymbolicWorld(network), planning=True, max_ticks=100)
        stats = record.planning
        assert (record.sequence, stats.decisions, stats.nodes, stats.expanded) == (sequence, decisions, nodes,
                                                                                   expanded), name


# --- an independent blocks world -------------------------------------------------------

def towers(blocks: list[str], rng: random.Random) -> list[list[str]]:
    order = blocks[:]
    rng.shuffle(order)
    result: list[list[str]] = []
    for block in order:
        if result and rng.random() < 0.5:
            rng.choice(result).append(block)
        else:
            result.append([block])
    return result


def facts(arrangement: list[list[str]]) -> set[tuple[str, ...]]:
    out: set[tuple[str, ...]] = set()
    for tower in arrangement:
        out.add(("ontable", tower[0]))
        out |= {("on", upper, lower) for lower, upper in zip(tower, tower[1:])}
        out.add(("clear", tower[-1]))
    return out


def step(state: frozenset, action: str, args: list[str]) -> frozenset | None:
    """The blocks world of `BLOCKS` by hand (a hand per block: no `handempty`): the state
    after the action, None if it is not applicable."""
    s = set(state)
    if action == "pick-up":
        (x,) = args
        if not ({("clear", x), ("ontable", x)} <= s) or ("holding", x) in s:
            return None
        s -= {("clear", x), ("ontable", x)}
        s.add(("holding", x))
    elif action == "put-down":
        (x,) = args
        if ("holding", x) not in s:
            return None
        s.remove(("holding", x))
        s |= {("clear", x), ("ontable", x)}
    elif action == "stack":
        x, y = args
        if x == y or not ({("holding", x), ("clear", y)} <= s):
            return None
        s -= {("holding", x), ("clear", y)}
        s |= {("clear", x), ("on", x, y)}
    elif action == "unstack":
        x, y = args
        if x == y or not ({("on", x, y), ("clear", x)} <= s):
            return None
        s -= {("on", x, y), ("clear", x)}
        s.add(("holding", x))
        s.add(("clear", y))
    return frozenset(s)


def moves(blocks: list[str]):
    for x in blocks:
        yield "pick-up", [x]
        yield "put-down", [x]
        for y in blocks:
            if x != y:
                yield "stack", [x, y]
                yield "unstack", [x, y]


def optimum(start: frozenset, goal: set, blocks: list[str]) -> int:
    seen, queue = {start: 0}, deque([start])
    while queue:
        state = queue.popleft()
        if goal <= state:
            return seen[state]
        for action, args in moves(blocks):
            nxt = step(state, action, args)
            if nxt is not None and nxt not in seen:
                seen[nxt] = seen[state] + 1
                queue.append(nxt)
    raise AssertionError("unsolvable")


def parse_behavior(name: str) -> tuple[str, list[str]]:
    for action in ("pick_up", "put_down", "unstack", "stack"):
        if name.startswith(action + "_"):
            return action.replace("_", "-"), name[len(action) + 1:].split("_")
    raise AssertionError(name)


def instance(tmp_path, n: int, seed: int, budget: int):
    rng = random.Random(seed)
    blocks = [chr(ord("a") + i) for i in range(n)]
    start, goal = facts(towers(blocks, rng)), {f for f in facts(towers(blocks, rng)) if f[0] == "on"}
    if not goal:
        goal = {("ontable", blocks[0])}
    fmt = lambda fs: " ".join("(" + " ".join(f) + ")" for f in sorted(fs))
    problem = (f"(define (problem p) (:domain blocks) (:objects {' '.join(blocks)})\n"
               f"  (:init {fmt(start)})\n  (:goal (and {fmt(goal)})))\n")
    (tmp_path / "d.pddl").write_text(BLOCKS)
    (tmp_path / "p.pddl").write_text(problem)
    text = import_pddl(tmp_path / "d.pddl", tmp_path / "p.pddl").replace("budget  = 50000", f"budget  = {budget}")
    return frozenset(start), goal, blocks, loads(text)


@settings(max_examples=12, deadline=None, derandomize=True)
@given(n=st.integers(2, 4), seed=st.integers(0, 10_000), budget=st.sampled_from([3, 20, 2000]))
def test_every_executed_plan_is_valid_and_a_full_budget_is_optimal(tmp_path_factory, n, seed, budget):
    tmp_path = tmp_path_factory.mktemp("bw")
    start, goal, blocks, network = instance(tmp_path, n, seed, budget)
    if goal <= start:
        return
    record = run(network, SymbolicWorld(network), planning=True, max_ticks=100)
    state = start
    for name in record.sequence:
        action, args = parse_behavior(name)
        state = step(state, action, args)
        assert state is not None, f"{name} is not applicable"
    assert record.achieved and goal <= state
    if budget == 2000:
        assert len(record.sequence) == optimum(start, goal, blocks)


def test_duplicates_are_detected_on_the_model_state_and_learning_carries_over(tmp_path):
    start, goal, blocks, network = instance(tmp_path, 4, 7, 2000)
    interpreter = Interpreter(network)
    planner = Planner(interpreter, SymbolicModel(interpreter, network.init), network.plan)
    tree = planner.build(interpreter.initial_state())
    assert tree.transposition_hits > 0 and tree.best.stop == "goals"
    assert len(tree.sequence) == optimum(start, goal, blocks)
    # A starved search stops at its frontier, and what it learned raises the bounds.
    starved = Planner(interpreter, SymbolicModel(interpreter, network.init),
                      dataclasses.replace(network.plan, budget=2))
    first = starved.build(interpreter.initial_state())
    assert first.expanded == 2 and first.best.stop == "frontier" and starved.learned
    assert max(starved.learned.values()) >= 1
