"""The laws rule `ebn` promises (spec/semantics.md section 14), as hypothesis properties.

Networks are drawn as `.bn` text, so every draw also passes through the parser and the
checker; few examples and few ticks each, to keep the suite fast.
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from bndsl import check_source
from bndsl.runtime.interpreter import Interpreter

FEW = settings(max_examples=25, deadline=None, suppress_health_check=list(HealthCheck))


@st.composite
def ebn_programs(draw, binary: bool = False, one_unit: bool = False, with_prob: bool = True,
                 order: str | None = None) -> str:
    """An ebn network over inputs x0.. (one per sensor): truth sensors ramp(x, 0, 1)
    (bool sensors x > 0.5 when ``binary``), goals with importance and relevance (some
    `goal not s`), behaviors with lists, preconditions some of them negated (`not s`),
    probabilities and resource uses (``one_unit``: one resource of one unit that every
    behavior uses)."""
    S, G, B = draw(st.integers(1, 4)), draw(st.integers(1, 3)), draw(st.integers(1, 6))
    R = 1 if one_unit else draw(st.integers(1, 3))
    units = [1] * R if one_unit else [draw(st.integers(1, 3)) for _ in range(R)]
    order = order or draw(st.sampled_from(["synchronous", "sequential"]))
    lines = ["network drawn", f"params {{ rule = ebn  order = {order}  beta = {draw(st.sampled_from([0, 0.5, 0.9]))} }}"]
    lines += [f"resource r{i} = {u}" for i, u in enumerate(units)]
    lines += [f"input x{i} : real" for i in range(S)]
    lines += [f"sensor s{i} = x{i} > 0.5" if binary else f"sensor s{i} : truth = ramp(x{i}, 0, 1)" for i in range(S)]
    for j in range(G):
        importance = draw(st.sampled_from([0, 0.3, 0.8, 1]))
        relevance = "" if binary or not draw(st.booleans()) else f" relevance s{draw(st.integers(0, S - 1))}"
        lines.append(f"goal g{j} = 1 importance {importance}{relevance}")
    for i in draw(st.lists(st.integers(0, S - 1), unique=True, max_size=2)):
        lines.append(f"goal not s{i} importance {draw(st.sampled_from([0.3, 1]))}")
    names = [f"s{i}" for i in range(S)] + [f"g{j}" for j in range(G)]
    for k in range(B):
        pre = draw(st.lists(st.integers(0, S - 1), unique=True, max_size=2))
        add = draw(st.lists(st.sampled_from(names), unique=True, max_size=3))
        rest = [n for n in names if n not in add]
        dele = draw(st.lists(st.sampled_from(rest), unique=True, max_size=2)) if rest else []

        def entry(name: str) -> str:
            if with_prob and not binary and draw(st.booleans()):
                return f"{name} prob {draw(st.sampled_from([0, 0.25, 0.9, 1]))}"
            return name
        clauses = []
        if pre:
            clauses.append("pre " + ", ".join(("not " if draw(st.booleans()) else "") + f"s{i}" for i in pre))
        if add:
            clauses.append("add " + ", ".join(map(entry, add)))
        if dele:
            clauses.append("del " + ", ".join(map(entry, dele)))
        if one_unit:
            clauses.append("uses r0")
        else:
            used = draw(st.lists(st.integers(0, R - 1), unique=True, max_size=R))
            if used:
                clauses.append("uses " + ", ".join(f"r{i} * {draw(st.integers(1, units[i]))}" for i in used))
        lines.append(f"behavior b{k} {{ {'  '.join(clauses)} }}")
    return "\n".join(lines) + "\n"


def interpreter_of(text: str) -> Interpreter:
    network, diagnostics = check_source(text)
    assert network is not None, (text, [d.message for d in diagnostics if d.severity == "error"])
    return Interpreter(network)


def input_ticks(draw, interpreter: Interpreter, ticks: int) -> list[dict]:
    unit = st.floats(0, 1, allow_nan=False)
    return [{name: draw(unit) for name in interpreter.input_names} for _ in range(ticks)]


@FEW
@given(st.data())
def test_resource_units_are_never_exceeded_in_a_tick(data) -> None:
    interpreter = interpreter_of(data.draw(ebn_programs()))
    network, state = interpreter.network, interpreter.initial_state()
    for inputs in input_ticks(data.draw, interpreter, 12):
        result = interpreter.tick(state, inputs)
        for r, resource in enumerate(network.resources):
            taken = sum(dict(network.behaviors[k].uses).get(r, 0) for k in result.running)
            assert taken <= resource.units
        assert len(set(result.running)) == len(result.running)
        assert result.selected == (result.running[0] if result.running else None)


def single_winner(executable: list[bool], activation: list[float], threshold: float) -> list[int]:
    """The documented mapping (spec/semantics.md section 14): with truths 0 or 1, unit
    probabilities and one resource of one unit that every behavior uses, ebn selects the
    executable behavior of highest activation, the earliest of equals, when that
    activation reaches max(0.01, the resource's threshold); else none."""
    best = None
    for k, (can, a) in enumerate(zip(executable, activation)):
        if can and (best is None or a > activation[best]):
            best = k
    if best is None or activation[best] < max(0.01, threshold):
        return []
    return [best]


@FEW
@given(st.data())
def test_binary_truths_and_one_unit_select_like_a_single_winner_network(data) -> None:
    interpreter = interpreter_of(data.draw(ebn_programs(binary=True, one_unit=True, with_prob=False)))
    state = interpreter.initial_state()
    for inputs in input_ticks(data.draw, interpreter, 12):
        result = interpreter.tick(state, inputs)
        expected = single_winner(result.executable.tolist(), result.activation.tolist(), float(result.thresholds[0]))
        assert list(result.running) == expected


@FEW
@given(st.data())
def test_executability_is_monotone_in_each_precondition_truth(data) -> None:
    """Raising τ(p) never lowers a behavior that needs p, never raises one that needs
    `not p` (whose precondition's truth 1 − τ(p) falls), and leaves the others alone."""
    interpreter = interpreter_of(data.draw(ebn_programs()))
    links = interpreter.ebn.links
    S = len(interpreter.sensor_names)
    truths = np.array(data.draw(st.lists(st.floats(0, 1), min_size=S, max_size=S)))
    sensor = data.draw(st.integers(0, S - 1))
    higher = truths.copy()
    higher[sensor] = data.draw(st.floats(float(truths[sensor]), 1))
    before, after = links.executability(truths), links.executability(higher)
    for k, behavior in enumerate(interpreter.network.behaviors):
        if sensor in behavior.pre_negated:
            assert after[k] <= before[k]
        elif sensor in behavior.pre:
            assert after[k] >= before[k]
        else:
            assert after[k] == before[k]


@FEW
@given(st.data())
def test_raising_importance_never_lowers_a_goal_adder_per_round(data) -> None:
    """Synchronous order, one round from the same state: a behavior that adds goal g and
    deletes no goal never loses activation when g's importance rises (its goal link
    grows; every other term of the round reads the unchanged previous state)."""
    text = data.draw(ebn_programs(order="synchronous"))
    goal = data.draw(st.integers(0, text.count("\ngoal g") - 1))
    line = next(l for l in text.splitlines() if l.startswith(f"goal g{goal} "))
    head, tail = line.split(" importance ")
    old, *rest = tail.split(" ", 1)
    new = data.draw(st.floats(float(old), 1))
    raised = f"{head} importance {new!r}" + (f" {rest[0]}" if rest else "")
    low, high = interpreter_of(text), interpreter_of(text.replace(line, raised))
    state = low.initial_state()
    for inputs in input_ticks(data.draw, low, 3):
        low.tick(state, inputs)
    inputs = input_ticks(data.draw, low, 1)[0]
    before = low.terms(state, inputs)[2]
    after = high.terms(state, inputs)[2]
    for k, behavior in enumerate(low.network.behaviors):
        if goal in behavior.add_goals and not behavior.del_goals:
            assert after[k] >= before[k]


def test_activations_stay_finite_over_100000_random_ticks() -> None:
    """A dense network at the gains' bounds (γ = δ = 1, β = 0.99, the logistic transfer
    off), 100,000 ticks of random truths: every number of the state stays finite, within
    the bounds section 14 proves (|a(k, g)| ≤ 1, |a(k)| ≤ G / (1 − β))."""
    text = """
network dense
params { rule = ebn  gamma = 1  delta = 1  beta = 0.99  max_rounds = 1  theta = 1 }
resource r = 1
input x0 : real
input x1 : real
input x2 : real
sensor s0 : truth = ramp(x0, 0, 1)
sensor s1 : truth = ramp(x1, 0, 1)
sensor s2 : truth = ramp(x2, 0, 1)
goal g0 = 1
goal g1 = 1
behavior b0 { pre s0  add s1, g0  del s2  uses r }
behavior b1 { pre s1  add s2, g1  del s0, g0 }
behavior b2 { pre s2  add s0  del s1, g1  uses r }
behavior b3 { pre s0, s2  add s1, g1  del s2 }
"""
    interpreter = interpreter_of(text)
    engine = interpreter.ebn
    state = interpreter.initial_state()
    rng = np.random.default_rng(11)
    truths = rng.uniform(size=(100_000, 3))
    zeros = np.zeros(2)
    for row in truths:          # straight to the evaluated spread: the inputs' path is tested elsewhere
        spread = engine.spread_evaluated(state, row, zeros, state.counts, (), np.ones(2))
        state = engine.successor(state, spread, spread.winner)
    bound = 2 / (1 - 0.99)
    assert np.isfinite(state.activation).all() and np.abs(state.activation).max() <= bound
    assert np.abs(state.goal_activation).max() <= 1.0 and all(math.isfinite(t) for t in state.thresholds)


@settings(max_examples=15, deadline=None, suppress_health_check=list(HealthCheck))
@given(st.data())
def test_random_ebn_networks_give_the_same_bytes_on_every_engine(data) -> None:
    """The numpy engine, the written-out round (`runtime.ebn_kernels`) and the generated C
    (when a compiler is installed), each forced by name, with and without the logistic
    transfer: the same trace to the byte."""
    from bndsl.runtime import c_backend
    from bndsl.runtime.trace import format_record, run_trace

    text = data.draw(ebn_programs())
    if data.draw(st.booleans()):
        text = text.replace("rule = ebn", "rule = ebn  transfer = true", 1)
    network, _ = check_source(text)
    records = input_ticks(data.draw, Interpreter(network), 8)
    traces = {engine: [format_record(r) for r in run_trace(network, records, None, engine)]
              for engine in ("numpy", "compiled")}
    if c_backend.available():
        traces["general"] = list(c_backend.run_trace_lines(network, records, engine="general"))
    assert traces["numpy"] == traces["compiled"]
    assert traces.get("general", traces["numpy"]) == traces["numpy"]


@settings(max_examples=15, deadline=None, suppress_health_check=list(HealthCheck))
@given(st.data())
def test_random_ebn_networks_agree_with_the_scalar_oracle(data) -> None:
    """Each engine variant against `tests/oracle_ebn.py` tick by tick, to the bit: rounds,
    the running set in grant order, the thresholds compared with and the activations (the
    numpy engine's slot-by-slot absmax and the grant's early stop included)."""
    from oracle_ebn import EbnOracle

    text = data.draw(ebn_programs())
    if data.draw(st.booleans()):
        text = text.replace("rule = ebn", "rule = ebn  transfer = true", 1)
    network, _ = check_source(text)
    records = input_ticks(data.draw, Interpreter(network), 6)
    for engine in ("numpy", "compiled"):
        interpreter = Interpreter(network, engine=engine)
        oracle = EbnOracle(network)
        state, reference = interpreter.initial_state(), oracle.initial_state()
        for inputs in records:
            got, want = interpreter.tick(state, inputs), oracle.tick(reference, inputs)
            assert (got.rounds, list(got.running)) == (want.rounds, want.running), engine
            assert got.thresholds.tolist() == want.thresholds, engine
            assert got.activation.tolist() == want.activation, engine
