"""Negated propositions under rule `ebn` (spec/semantics.md section 14): a precondition
`not p` has truth 1 − τ(p), the behaviors deleting p feed it and those adding p inhibit
it; `goal not p` is achieved by deleting p.  Values are worked out by hand from the
table of links."""

from __future__ import annotations

import numpy as np
import pytest

from bndsl import check_source, linkplan
from bndsl.formatter import format_program
from bndsl.parser import parse
from bndsl.runtime.ebn import EbnEngine
from bndsl.runtime.interpreter import Interpreter
from bndsl.runtime.strips import StripsProblem

HAND = """
network hand
params { rule = ebn  order = sequential  max_rounds = 1 }
sensor near : truth = 0.25
sensor holding
goal done = 1
goal not near importance 0.5
behavior deliver { pre not near, holding  add done }
behavior back_off { del near prob 0.8 }
behavior approach { add near prob 0.5 }
behavior grab { pre not holding  add holding }
"""
"""deliver needs `not near` (λ = 0.75) and holding (0 until set); back_off deletes near
(deliver's successor, and it achieves `not near`), approach adds near (deliver's conflictor,
and it undoes `not near`); grab needs `not holding` and adds holding itself."""


def network(text: str):
    net, diagnostics = check_source(text)
    assert net is not None, [d.message for d in diagnostics]
    return net


def test_the_link_plan_turns_a_negated_precondition_around() -> None:
    plan = linkplan.derive(network(HAND))
    # deliver (0) is enabled by back_off (1), which deletes near, and by grab (3), which
    # adds holding; approach (2), which adds near, conflicts with it
    assert [(p.holder, p.other, p.shared) for p in plan.enabling] == [(0, 1, (0,)), (0, 3, (1,))]
    assert [(p.holder, p.other, p.shared) for p in plan.conflicting] == [(0, 2, (0,))]
    assert plan.pre_negated == ((0,), (), (), (1,))


@pytest.mark.parametrize("engine", ["numpy", "compiled"])
def test_negated_precondition_values(engine: str) -> None:
    net = network(HAND)
    ebn = EbnEngine(net, "ebn", engine=engine)
    state = ebn.initial_state()
    counts = np.array([0, 1], dtype=np.int64)           # holding is true
    spread = ebn.spread(state, (), counts)
    # deliver: (1 − 0.25) · 1; grab: not holding = 1 − 1
    assert spread.executability.tolist() == [0.75, 1.0, 1.0, 0.0]
    # the goal `not near` wants 1 − (1 − 0.25)
    assert spread.goals.tolist() == [1.0, 1.0 - (1.0 - 0.25)]
    done, not_near = spread.goal_activation[:, 0].tolist(), spread.goal_activation[:, 1].tolist()
    gamma, delta = 0.8, 0.7
    assert done[0] == gamma * 1.0                              # deliver's goal link
    # sequential: back_off reads deliver's new 0.8; successor γ · (1 − λ) · a · ex, λ = 0.75
    assert done[1] == ((gamma * (1.0 - (1.0 - 0.25))) * (gamma * 1.0)) * 0.8
    # approach: conflictor −δ · λ · a · ex
    assert done[2] == ((-delta * (1.0 - 0.25)) * (gamma * 1.0)) * 0.5
    # `not near`: deleting near achieves it (ex of `del near prob 0.8`), adding undoes it
    assert not_near[1] == (gamma * 0.5) * 0.8
    assert not_near[2] == (-delta * 0.5) * 0.5
    assert not_near[0] == 0.0 and not_near[3] == 0.0


def test_engines_agree_on_negation_over_many_truths() -> None:
    rng = np.random.default_rng(7)
    net = network(HAND.replace("sensor near : truth = 0.25", "input x : real\nsensor near : truth = x")
                  .replace("max_rounds = 1", "max_rounds = 3"))
    engines = [EbnEngine(net, "ebn", engine=e) for e in ("numpy", "compiled")]
    states = [e.initial_state() for e in engines]
    for _ in range(30):
        x, counts = (float(rng.uniform(-0.2, 1.2)),), np.array([0, int(rng.integers(0, 2))], dtype=np.int64)
        results = []
        for engine, state in zip(engines, states):
            spread = engine.spread(state, x, counts)
            engine.commit(state, spread, spread.winner)
            results.append((spread.executability.tobytes(), spread.activation.tobytes(),
                            spread.goal_activation.tobytes(), spread.running))
        assert results[0] == results[1]


def test_negated_state_precondition_is_executable_while_false() -> None:
    net = network("""
network pick
params { rule = ebn  state = strips }
sensor holding
goal holding
behavior grab { pre not holding  add holding }
behavior drop { pre holding  del holding }
""")
    assert StripsProblem.of(net) is None          # a bitset test reads positive bits only
    interpreter = Interpreter(net)
    for counts, executable in (([0], [True, False]), ([1], [False, True])):
        truths, _ = interpreter.evaluate((), np.array(counts, dtype=np.int64))
        assert interpreter.executable(truths).tolist() == executable


def test_negations_round_trip_through_the_formatter() -> None:
    program, diagnostics = parse(HAND)
    assert not diagnostics
    text = format_program(program, HAND)
    assert "goal not near importance 0.5" in text and "pre not near, holding" in text
    assert parse(text)[0] == program
    negated = [item for item in program.items if getattr(item, "negated", False) is True]
    assert [g.name.id for g in negated] == ["near"]


def test_a_negated_goal_is_named_not_sensor_and_reached_only_through_its_sensor() -> None:
    net = network(HAND)
    assert [g.name for g in net.goals] == ["done", "not_near"]
    _, diagnostics = check_source(HAND.replace("behavior grab { pre not holding  add holding }",
                                               "behavior grab { add not_near }"))
    assert [d.code for d in diagnostics if d.is_error] == ["BN0104"]
