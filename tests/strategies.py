"""Hypothesis strategies for random `ir.Network`s, input sequences and expressions.

Networks are generated as IR directly (not as source), so the interpreter's properties
are tested independently of the parser, over shapes a hand-written corpus would miss:
behaviors without preconditions, propositions nobody adds, self-conflicts, goals named
by sensors, several rounds per tick, switched-off resets.
"""

from __future__ import annotations

import math

from hypothesis import strategies as st

from bndsl import ir

R, Bo = ir.REAL_T, ir.BOOL_T
ARRAY = 4

# Inputs of every generated network: x0, x1 (real), v (real[4]), flag (bool).
INPUTS = (ir.Input("x0", R), ir.Input("x1", R), ir.Input("v", ir.ValueType(ir.REAL, ARRAY)), ir.Input("flag", Bo))
OUTPUTS = (ir.Output("speed", R, 0.0), ir.Output("grip", Bo, False))

finite = st.floats(min_value=-1000, max_value=1000, allow_nan=False, allow_infinity=False)
special = st.sampled_from([0.0, -0.0, 1.0, -1.0, math.inf, -math.inf, math.nan, 1e308, -1e308, 5e-324])
real_values = st.one_of(finite, finite, finite, special)


def real_exprs(allow_sensors: int = 0) -> st.SearchStrategy[ir.Expr]:
    """Real-typed expressions over the inputs (and bools of sensors < ``allow_sensors``)."""
    leaves = st.one_of(
        real_values.map(lambda x: ir.Const(x, R)),
        st.sampled_from([0, 1]).map(lambda i: ir.InputRef(i, R)),
        st.integers(0, ARRAY - 1).map(lambda e: ir.InputElem(2, e, R)),
        st.sampled_from(["min", "max", "sum"]).map(lambda f: ir.Call(f, (ir.InputRef(2, INPUTS[2].type),), R)),
    )

    def extend(children):
        return st.one_of(
            st.tuples(st.sampled_from(["+", "-", "*", "/"]), children, children).map(
                lambda t: ir.Binary(t[0], t[1], t[2], R)),
            children.map(lambda c: ir.Unary("-", c, R)),
            st.tuples(bool_exprs_flat(allow_sensors), children, children).map(lambda t: ir.IfElse(t[0], t[1], t[2], R)),
            st.tuples(st.sampled_from(["min", "max", "sum"]), st.lists(children, min_size=1, max_size=3)).map(
                lambda t: ir.Call(t[0], tuple(t[1]), R)),
            children.map(lambda c: ir.Call("abs", (c,), R)),
        )

    return st.recursive(leaves, extend, max_leaves=6)


def bool_exprs_flat(allow_sensors: int = 0) -> st.SearchStrategy[ir.Expr]:
    """Small bool expressions: comparisons of inputs with constants, the bool input, sensors."""
    comparison = st.tuples(st.sampled_from(ir.COMPARISON_OPS),
                           st.one_of(st.sampled_from([0, 1]).map(lambda i: ir.InputRef(i, R)),
                                     st.integers(0, ARRAY - 1).map(lambda e: ir.InputElem(2, e, R)),
                                     st.sampled_from(["min", "max"]).map(
                                         lambda f: ir.Call(f, (ir.InputRef(2, INPUTS[2].type),), R))),
                           finite.map(lambda x: ir.Const(x, R))).map(lambda t: ir.Binary(t[0], t[1], t[2], Bo))
    options = [comparison, comparison, st.just(ir.InputRef(3, Bo))]
    if allow_sensors:
        options.append(st.integers(0, allow_sensors - 1).map(lambda i: ir.SensorRef(i)))
    return st.one_of(*options)


def bool_exprs(allow_sensors: int = 0) -> st.SearchStrategy[ir.Expr]:
    def extend(children):
        return st.one_of(
            st.tuples(st.sampled_from(["and", "or"]), children, children).map(lambda t: ir.Binary(t[0], t[1], t[2], Bo)),
            children.map(lambda c: ir.Unary("not", c, Bo)),
            st.tuples(st.sampled_from(["any", "all"]), st.lists(children, min_size=1, max_size=3)).map(
                lambda t: ir.Call(t[0], tuple(t[1]), Bo)),
            st.tuples(st.sampled_from(ir.COMPARISON_OPS), real_exprs(), real_exprs()).map(
                lambda t: ir.Binary(t[0], t[1], t[2], Bo)),
        )

    return st.recursive(bool_exprs_flat(allow_sensors), extend, max_leaves=4)


@st.composite
def networks(draw, max_behaviors: int = 7, max_sensors: int = 7, rule: str | None = None,
             params: bool = True) -> ir.Network:
    """A random, well-formed network over `INPUTS` and `OUTPUTS`."""
    n_sensors = draw(st.integers(1, max_sensors))
    sensors = []
    for i in range(n_sensors):
        if draw(st.booleans()):
            sensors.append(ir.Sensor(f"s{i}", None))
        else:
            # computed sensors may read earlier sensors only (no cycles)
            sensors.append(ir.Sensor(f"s{i}", draw(bool_exprs_flat(allow_sensors=i))))
    goals = []
    for j in range(draw(st.integers(0, 3))):
        if draw(st.booleans()):
            goals.append(ir.Goal(f"g{j}", draw(st.one_of(real_exprs(), bool_exprs_flat())), None))
        else:
            goals.append(ir.Goal(f"g{j}", None, draw(st.integers(0, n_sensors - 1)), draw(st.booleans())))
    sensor_goals = {}
    for j, g in enumerate(goals):
        if g.sensor is not None:
            sensor_goals.setdefault(g.sensor, []).append(j)
    expr_goals = [j for j, g in enumerate(goals) if g.expr is not None]
    behaviors = []
    n_behaviors = draw(st.integers(1, max_behaviors))
    subset = lambda items, most: draw(st.lists(st.sampled_from(items), max_size=most, unique=True)) if items else []
    sensor_ids = list(range(n_sensors))
    for k in range(n_behaviors):
        pre = subset(sensor_ids, 3)
        add_s = subset(sensor_ids, 3)
        del_s = subset(sensor_ids, 2)
        add_g = sorted(set(subset(expr_goals, 2)) | {j for s in add_s for j in sensor_goals.get(s, [])})
        del_g = sorted(set(subset(expr_goals, 1)) | {j for s in del_s for j in sensor_goals.get(s, [])})
        actions = []
        if draw(st.booleans()):
            actions.append(ir.Assign(0, draw(real_exprs(allow_sensors=n_sensors))))
        if draw(st.booleans()):
            actions.append(ir.Assign(1, draw(bool_exprs_flat(allow_sensors=n_sensors))))
        behaviors.append(ir.Behavior(f"b{k}", tuple(pre), tuple(add_s), tuple(del_s), tuple(add_g),
                                     tuple(del_g), tuple(actions)))
    if params:
        p = ir.Params(
            phi=draw(st.sampled_from([20.0, 5.0, 50.0])),
            gamma=draw(st.sampled_from([70.0, 30.0, 90.0])),
            delta=draw(st.sampled_from([50.0, 10.0, 80.0])),
            theta=draw(st.sampled_from([45.0, 15.0, 80.0])),
            pi=draw(st.sampled_from([20.0, 10.0, 40.0])),
            rule=rule or draw(st.sampled_from(["mkc", "maes89"])),
            max_rounds=draw(st.sampled_from([100, 3, 10])),
            reset_theta=draw(st.sampled_from([True, True, False])),
            reset_winner=draw(st.sampled_from([True, True, False])),
        )
    else:
        p = ir.Params(rule=rule or "mkc")
    init = tuple(draw(st.integers(0, 2)) if s.is_state else 0 for s in sensors)
    return ir.Network("random", "<hypothesis>", p, None, INPUTS, OUTPUTS, tuple(sensors), tuple(goals),
                      tuple(behaviors), init,
                      tuple(i for i, s in enumerate(sensors) if not s.is_state))   # they read earlier ones only


def input_records(network: ir.Network, min_size: int = 1, max_size: int = 12) -> st.SearchStrategy[list[dict]]:
    """Sequences of input mappings for ``network``; some set state propositions."""
    state_names = [s.name for s in network.sensors if s.is_state]
    record = st.fixed_dictionaries(
        {"x0": real_values, "x1": finite, "v": st.lists(finite, min_size=ARRAY, max_size=ARRAY), "flag": st.booleans()},
        optional={name: st.one_of(st.booleans(), st.integers(0, 3)) for name in state_names},
    )
    return st.lists(record, min_size=min_size, max_size=max_size)
