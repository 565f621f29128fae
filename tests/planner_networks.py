"""Random symbolic networks for the planner's property tests, and loaders for the examples.

Symbolic networks only: every sensor is a state proposition (no inputs), goals name
sensors, and the `init` counts are 0..2, so that the symbolic forward model, the
breadth-first baseline and the real symbolic world all apply.  Behaviors may have no
preconditions and may add what they need: the degenerate shapes are where activations
collapse to equal vectors, which is what gives the transposition table work to do.
"""

from __future__ import annotations

from pathlib import Path

from hypothesis import strategies as st

import bndsl
from bndsl import ir

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
SYMBOLIC_EXAMPLES = ("chain", "two_handed_robot", "blocks_world", "khepera_symbolic")


def example(name: str) -> ir.Network:
    return bndsl.load(EXAMPLES / f"{name}.bn")


def symbolic_network(n_sensors: int, behaviors: list[tuple[tuple[int, ...], tuple[int, ...], tuple[int, ...]]],
                     goal_sensors: tuple[int, ...], init: tuple[int, ...],
                     plan: ir.Plan | None = None) -> ir.Network:
    """An IR network of state propositions ``p0..``; each behavior is (pre, add, del) and a
    goal naming sensor s is added/deleted with it (as the checker resolves `goal NAME`)."""
    sensors = tuple(ir.Sensor(f"p{i}", None) for i in range(n_sensors))
    goals = tuple(ir.Goal(f"p{s}", None, s) for s in goal_sensors)
    goal_of = {s: j for j, s in enumerate(goal_sensors)}
    built = []
    for k, (pre, add, delete) in enumerate(behaviors):
        built.append(ir.Behavior(
            f"b{k}", tuple(pre), tuple(add), tuple(delete),
            tuple(goal_of[s] for s in add if s in goal_of),
            tuple(goal_of[s] for s in delete if s in goal_of), ()))
    return ir.Network("generated", "<generated>", ir.Params(), plan, (), (), sensors, goals, tuple(built),
                      tuple(init), ())


@st.composite
def symbolic_networks(draw) -> ir.Network:
    n = draw(st.integers(2, 5))
    props = st.integers(0, n - 1)
    sets = lambda lo, hi: st.lists(props, min_size=lo, max_size=hi, unique=True).map(lambda x: tuple(sorted(x)))
    behaviors = draw(st.lists(st.tuples(sets(0, 2), sets(1, 2), sets(0, 2)), min_size=2, max_size=5))
    goal_sensors = draw(sets(1, 2))
    init = tuple(draw(st.lists(st.integers(0, 2), min_size=n, max_size=n)))
    return symbolic_network(n, behaviors, goal_sensors, init)


plan_settings = st.builds(
    ir.Plan,
    breadth=st.integers(1, 3),
    depth=st.integers(1, 5),
    score=st.sampled_from([None, "paper"]),
)


def symbolic_trees(network: ir.Network):
    """The Python planner's tree of one decision from the initial state on the symbolic
    model, and the generated planner's chosen path and node count for the same decision
    (the compiled network's `NAME_plan` with the symbolic model)."""
    from bndsl.runtime import c_backend
    from bndsl.runtime.interpreter import Interpreter
    from bndsl.runtime.planner import Planner
    from bndsl.runtime.worlds.symbolic import SymbolicModel

    interpreter = Interpreter(network)
    tree = Planner(interpreter, SymbolicModel(interpreter, network.init)).build(interpreter.initial_state())
    compiled = c_backend.CompiledNetwork(network)
    state, inputs, planner = compiled.buffer("state"), compiled.buffer("inputs"), compiled.buffer("planner")
    compiled.init(state)
    compiled.init_inputs(inputs)
    length = compiled.plan(planner, state, inputs, None)
    return tree, tuple(compiled.plan_step(planner, i) for i in range(length)), compiled.plan_nodes(planner)
