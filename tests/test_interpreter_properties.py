"""Property tests: every law spec/semantics.md promises, over generated networks.

Networks come from `strategies.networks` (IR built directly, both dialects, odd
shapes included) and input sequences from `input_records`.  The scalar `oracle`
is the reference for the Δ terms and for whole ticks.  Example counts are modest so the
suite stays fast on two shared cores.
"""

from __future__ import annotations

import dataclasses
import math
import os

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from bndsl import ir
from bndsl.runtime.interpreter import Interpreter
from bndsl.runtime.selection import TIE_TOLERANCE
from bndsl.runtime.trace import format_record, trace_record
from oracle import Oracle
from strategies import input_records, networks

EXAMPLES = int(os.environ.get("BNDSL_EXAMPLES", "40"))
"""Examples per property; raise it for a thorough run (``BNDSL_EXAMPLES=500 pytest ...``)."""
FAST = settings(max_examples=EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.too_slow])
FEW = settings(max_examples=3, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@st.composite
def runs(draw, rule=None, max_size=12, **kwargs):
    network = draw(networks(rule=rule, **kwargs))
    return network, draw(input_records(network, max_size=max_size))


def ticks(network, records, rule=None, engine=None):
    it = Interpreter(network, rule, engine=engine)
    state = it.initial_state()
    for inputs in records:
        before = state.copy()
        yield it, before, inputs, it.tick(state, inputs), state


@FAST
@given(runs())
def test_non_executable_behavior_is_never_selected(run):
    network, records = run
    for it, _, _, result, _ in ticks(network, records):
        if result.selected is not None:
            assert result.executable[result.selected]
        assert result.winner is None or result.executable[result.winner]


@FAST
@given(runs())
def test_winner_has_largest_activation_among_candidates_above_threshold(run):
    network, records = run
    for it, _, _, result, _ in ticks(network, records):
        candidates = result.executable & (result.activation > result.theta)
        if result.winner is None:
            assert not candidates.any()
            continue
        assert candidates[result.winner]
        best = result.activation[candidates].max()
        assert result.activation[result.winner] >= best - TIE_TOLERANCE * best
        # earlier candidates lost by more than the tie tolerance
        for b in np.flatnonzero(candidates):
            if b < result.winner:
                assert result.activation[b] < best - TIE_TOLERANCE * best


@FAST
@given(runs())
def test_empty_round_lowers_theta_by_ten_percent_and_selection_restores_it(run):
    network, records = run
    p = network.params
    for it, before, _, result, after in ticks(network, records):
        theta = before.theta
        for _ in range(result.rounds - 1):       # every empty round before the last
            theta = theta * 0.9
        assert result.theta == theta
        if result.winner is None:
            assert result.theta_after == theta * 0.9
        else:
            assert result.theta_after == result.theta
        if result.selected is not None and p.reset_theta:
            assert after.theta == p.theta
        else:
            assert after.theta == result.theta_after


@FAST
@given(runs())
def test_threshold_loop_stops_after_max_rounds(run):
    network, records = run
    for it, _, _, result, _ in ticks(network, records):
        assert 1 <= result.rounds <= network.params.max_rounds
        if result.winner is None:
            assert result.rounds == network.params.max_rounds


def test_nothing_executable_runs_exactly_max_rounds_and_selects_nothing():
    sensor = ir.Sensor("p", None)
    behavior = ir.Behavior("b", (0,), (), (), (), (), ())
    network = ir.Network("n", "<test>", ir.Params(max_rounds=7), None, (), (), (sensor,), (), (behavior,), (0,), ())
    it = Interpreter(network)
    state = it.initial_state()
    result = it.tick(state, {})
    assert (result.rounds, result.selected, result.winner) == (7, None, None)
    assert state.theta == 45.0 * 0.9 ** 7 or math.isclose(state.theta, 45.0 * 0.9 ** 7)


@FAST
@given(runs(max_size=6), st.sampled_from(["mkc", "maes89"]))
def test_each_delta_term_equals_the_scalar_oracle(run, rule):
    network, records = run
    oracle = Oracle(network, rule)
    it = Interpreter(network, rule)
    state = it.initial_state()
    for inputs in records:
        d1, d2, d3 = it.terms(state, inputs)
        counts = list(state.counts)
        for i, s in enumerate(network.sensors):
            if s.is_state and s.name in inputs:
                counts[i] = int(inputs[s.name])
        _, truths, goals = oracle.sensors_and_goals(inputs, counts)
        o1, o2, o3 = oracle.terms(state.activation.tolist(), truths, goals)
        np.testing.assert_allclose(d1, o1, rtol=1e-12, atol=1e-9)
        np.testing.assert_allclose(d2, o2, rtol=1e-12, atol=1e-9)
        np.testing.assert_allclose(d3, o3, rtol=1e-9, atol=1e-9)
        it.tick(state, inputs)


@FAST
@given(runs(max_size=10), st.sampled_from(["mkc", "maes89"]), st.sampled_from(["compiled", "numpy"]))
def test_whole_ticks_equal_the_scalar_oracle(run, rule, kernel):
    """Rounds, θ, selections and outputs equal the oracle's until a near tie, where the
    two may legitimately round differently; for both threshold-loop kernels."""
    network, records = run
    oracle = Oracle(network, rule)
    ostate = oracle.initial_state()
    for it, _, inputs, result, _ in ticks(network, records, rule, kernel):
        expected = oracle.tick(ostate, inputs)
        np.testing.assert_allclose(result.activation, expected.activation, rtol=1e-9, atol=1e-9)
        assert result.executable.tolist() == expected.executable
        assert result.truths.tolist() == expected.truths
        np.testing.assert_allclose(result.goals, expected.goals, rtol=0, atol=0)
        assert result.rounds == expected.rounds
        assert result.theta == expected.theta
        if _near_tie(result):
            return
        assert result.selected == expected.selected
        assert _same_outputs(result.outputs, expected.outputs)


@FAST
@given(runs(max_size=12), st.sampled_from(["mkc", "maes89"]))
def test_compiled_and_numpy_kernels_agree(run, rule):
    network, records = run
    pairs = zip(ticks(network, records, rule, "compiled"), ticks(network, records, rule, "numpy"))
    for (_, _, _, compiled, _), (_, _, _, vectorized, _) in pairs:
        # the same operations in the same order: equal to the last bit, ties included
        assert compiled.activation.tobytes() == vectorized.activation.tobytes()
        assert (compiled.rounds, compiled.theta, compiled.selected) == \
            (vectorized.rounds, vectorized.theta, vectorized.selected)


def _same_outputs(a: dict, b: dict) -> bool:
    return a.keys() == b.keys() and all(
        (x != x and y != y) or (x == y and type(x) is type(y)) for x, y in zip(a.values(), b.values()))


def _near_tie(result, rtol: float = 1e-6) -> bool:
    """True when the selection hinged on a near-equality (two candidates, or a candidate
    and θ, within ``rtol``): reorderings may then round either way."""
    a = result.activation[result.executable]
    if len(a) == 0:
        return False
    theta = result.theta
    if np.any(np.abs(a - theta) <= rtol * max(theta, 1e-300)):
        return True
    top = np.sort(a[a > theta])[::-1]
    return len(top) >= 2 and top[0] - top[1] <= rtol * top[0]


@FEW
@given(networks(max_behaviors=6, rule="mkc"), st.integers(0, 2 ** 32 - 1))
def test_activations_stay_finite_and_non_negative_over_100000_ticks(network, seed):
    """Random truths and goals each tick (what any input can produce), 100,000 ticks."""
    network = dataclasses.replace(network, params=dataclasses.replace(
        network.params, phi=1e3, gamma=1e3, delta=1e3, max_rounds=2))
    for rule, kernel in (("mkc", "compiled"), ("maes89", "numpy")):
        it = Interpreter(network, rule, engine=kernel)
        rng = np.random.default_rng(seed)
        n = 100_000
        truths = rng.random((n, len(network.sensors))) < 0.5
        goals = rng.random((n, len(network.goals)))
        goals[rng.random(goals.shape) < 0.3] = 0.0
        state = it.initial_state()
        low, high = 0.0, 0.0
        for t in range(n):
            spread = it.spread_evaluated(state, truths[t], goals[t])
            state = it.successor(state, spread, spread.winner)
            low = min(low, spread.activation.min(initial=0.0))
            high = max(high, spread.activation.max(initial=0.0))
        assert low >= 0.0
        assert math.isfinite(high) and high <= network.params.pi * len(network.behaviors) + 1e-6 * high


@FAST
@given(runs(max_size=4), st.sampled_from(["mkc", "maes89"]), st.data())
def test_raising_a_goal_never_lowers_a_behavior_that_adds_it_and_deletes_no_goal(run, rule, data):
    """Within one round, before the normalization (which rescales every behavior by the
    same factor and so may lower any single one; spec/semantics.md section 10)."""
    network, records = run
    adders = [(b, g) for b, beh in enumerate(network.behaviors) if not beh.del_goals for g in beh.add_goals]
    assume(adders)
    b, g = data.draw(st.sampled_from(adders))
    it = Interpreter(network, rule)
    state = it.initial_state()
    for inputs in records[:-1]:
        it.tick(state, inputs)
    values, _ = it.convert_inputs(records[-1])
    truths, goals = it.evaluate(values, state.counts)
    raised = goals.copy()
    raised[g] = data.draw(st.floats(min_value=goals[g], max_value=1.0))
    links = it.topology.links(truths)
    internal = it.topology.internal(state.activation, links)
    before = state.activation + (links.state_drive + it.topology.goal_drive(goals)) + internal
    after = state.activation + (links.state_drive + it.topology.goal_drive(raised)) + internal
    assert max(0.0, after[b]) >= max(0.0, before[b])


def _renamed(network: ir.Network, names: list[str]) -> ir.Network:
    behaviors = tuple(dataclasses.replace(b, name=n) for b, n in zip(network.behaviors, names))
    return dataclasses.replace(network, behaviors=behaviors)


@FAST
@given(runs(), st.randoms(use_true_random=False))
def test_renaming_behaviors_does_not_change_selections(run, random):
    network, records = run
    names = [f"renamed_{i}_{random.randint(0, 999)}" for i in range(len(network.behaviors))]
    random.shuffle(names)
    first = [r.selected for *_, r, _ in ticks(network, records)]
    second = [r.selected for *_, r, _ in ticks(_renamed(network, names), records)]
    assert first == second


def permute(network: ir.Network, behavior_order: list[int], sensor_order: list[int],
            goal_order: list[int]) -> ir.Network:
    """The same network with behaviors, sensors and goals declared in another order
    (``*_order[new] = old``); every index is remapped."""
    s_new = {old: new for new, old in enumerate(sensor_order)}
    g_new = {old: new for new, old in enumerate(goal_order)}

    def remap(expr):
        if isinstance(expr, ir.SensorRef):
            return ir.SensorRef(s_new[expr.index])
        if isinstance(expr, (ir.Unary, ir.Binary, ir.IfElse, ir.Call)):
            changes = {}
            for f in dataclasses.fields(expr):
                v = getattr(expr, f.name)
                if isinstance(v, tuple) and f.name == "args":
                    changes[f.name] = tuple(remap(a) for a in v)
                elif f.name in ("operand", "left", "right", "cond", "then", "otherwise"):
                    changes[f.name] = remap(v)
            return dataclasses.replace(expr, **changes)
        return expr

    sensors = tuple(dataclasses.replace(network.sensors[old], expr=remap(network.sensors[old].expr))
                    for old in sensor_order)
    goals = tuple(dataclasses.replace(network.goals[old], expr=remap(network.goals[old].expr),
                                      sensor=None if network.goals[old].sensor is None else s_new[network.goals[old].sensor])
                  for old in goal_order)
    behaviors = tuple(
        dataclasses.replace(
            network.behaviors[old],
            pre=tuple(s_new[i] for i in network.behaviors[old].pre),
            add_sensors=tuple(s_new[i] for i in network.behaviors[old].add_sensors),
            del_sensors=tuple(s_new[i] for i in network.behaviors[old].del_sensors),
            add_goals=tuple(g_new[i] for i in network.behaviors[old].add_goals),
            del_goals=tuple(g_new[i] for i in network.behaviors[old].del_goals),
            actions=tuple(dataclasses.replace(a, expr=remap(a.expr)) for a in network.behaviors[old].actions),
        )
        for old in behavior_order)
    init = tuple(network.init[old] for old in sensor_order)
    return dataclasses.replace(network, sensors=sensors, goals=goals, behaviors=behaviors, init=init,
                               sensor_order=tuple(s_new[i] for i in network.sensor_order))


@FAST
@given(runs(), st.randoms(use_true_random=False))
def test_reordering_declarations_changes_selections_only_through_ties(run, random):
    network, records = run
    b_order = list(range(len(network.behaviors)))
    s_order = list(range(len(network.sensors)))
    g_order = list(range(len(network.goals)))
    for order in (b_order, s_order, g_order):
        random.shuffle(order)
    shuffled = permute(network, b_order, s_order, g_order)
    for (_, _, _, original, _), (_, _, _, moved, _) in zip(ticks(network, records), ticks(shuffled, records)):
        np.testing.assert_allclose(moved.activation, original.activation[b_order], rtol=1e-9, atol=1e-9)
        if _near_tie(original) or _near_tie(moved):
            return      # from here on the two runs may legitimately differ
        expected = None if original.selected is None else b_order.index(original.selected)
        assert moved.selected == expected


def _tie_network(order: tuple[str, str]) -> ir.Network:
    """Two behaviors, identical but for their names: an exact tie every tick."""
    behaviors = tuple(ir.Behavior(n, (), (), (), (0,), (), ()) for n in order)
    goal = ir.Goal("g", ir.Const(1.0, ir.REAL_T), None)
    return ir.Network("tie", "<test>", ir.Params(), None, (), (), (), (goal,), behaviors, (), ())


def test_a_tie_goes_to_the_earlier_declared_behavior():
    for order in (("first", "second"), ("second", "first")):
        it = Interpreter(_tie_network(order))
        result = it.tick(it.initial_state(), {})
        assert it.behavior_names[result.selected] == order[0]


@FAST
@given(runs())
def test_same_program_and_inputs_give_a_byte_identical_trace(run):
    network, records = run

    def trace() -> str:
        it = Interpreter(network)
        state = it.initial_state()
        return "\n".join(format_record(trace_record(it, it.tick(state, r))) for r in records)

    assert trace() == trace()


# --- the tick API -----------------------------------------------------------------------


@FAST
@given(runs(max_size=8))
def test_spread_is_pure_and_tick_is_spread_then_commit(run):
    network, records = run
    it = Interpreter(network)
    a, b = it.initial_state(), it.initial_state()
    for inputs in records:
        key = b.key()
        spread = it.spread(b, inputs)
        assert b.key() == key                      # spread did not touch the state
        successor = it.successor(b, spread, spread.winner)
        committed = it.commit(b, spread, spread.winner)
        assert b.key() == successor.key()
        ticked = it.tick(a, inputs)
        assert a.key() == b.key() and a.tick == b.tick
        assert ticked.selected == committed.selected and _same_outputs(ticked.outputs, committed.outputs)


@FAST
@given(runs(max_size=8), st.data())
def test_forced_tick_spreads_like_an_unforced_one_and_resets_the_forced_behavior(run, data):
    network, records = run
    it = Interpreter(network)
    free, forced = it.initial_state(), it.initial_state()
    for inputs in records:
        forced_copy = forced.copy()
        own = it.spread(forced_copy, inputs)
        runnable = np.flatnonzero(own.executable).tolist()
        choice = data.draw(st.sampled_from(runnable)) if runnable else None
        if choice is None:
            result = it.tick(forced, inputs)
        else:
            result = it.tick(forced, inputs, forced=choice)
            assert result.selected == choice
            assert result.rounds == own.rounds and np.array_equal(result.activation, own.activation)
            if network.params.reset_winner:
                assert forced.activation[choice] == 0.0
            if network.params.reset_theta:
                assert forced.theta == network.params.theta
        it.tick(free, inputs)


def test_forcing_a_non_executable_behavior_is_an_error():
    sensor = ir.Sensor("p", None)
    behaviors = (ir.Behavior("needs_p", (0,), (), (), (), (), ()), ir.Behavior("free", (), (), (), (), (), ()))
    network = ir.Network("n", "<test>", ir.Params(), None, (), (), (sensor,), (), behaviors, (0,), ())
    it = Interpreter(network)
    with pytest.raises(ValueError, match="not executable"):
        it.tick(it.initial_state(), {}, forced="needs_p")


@settings(max_examples=60, deadline=None)
@given(networks(max_behaviors=4), st.data())
def test_apply_effects_deletes_then_adds_and_floors_at_zero(network, data):
    it = Interpreter(network)
    counts = np.array(data.draw(st.lists(st.integers(0, 3), min_size=len(network.sensors),
                                         max_size=len(network.sensors))), dtype=np.int64)
    b = data.draw(st.integers(0, len(network.behaviors) - 1))
    behavior = network.behaviors[b]
    original = counts.copy()
    result = it.apply_effects(counts, b)
    np.testing.assert_array_equal(counts, original)       # a new array; the argument is untouched
    for s in range(len(network.sensors)):
        expected = counts[s]
        if s in behavior.del_sensors:
            expected = max(0, expected - 1)
        if s in behavior.add_sensors:
            expected += 1
        assert result[s] == expected
