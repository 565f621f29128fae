"""Permanent goals (`goal NAME permanent`): achieved like any goal, but they keep feeding
the behaviors that add them, and under maes89 they are protected once achieved."""

import pytest

from bndsl import loads
from bndsl.runtime.interpreter import Interpreter

SOURCE = """
network keeper
params {{ rule = {rule} }}
sensor charged
sensor near_dock
goal charged{permanent}
init {{ near_dock }}
behavior dock {{
    pre near_dock
    add charged
}}
behavior wander {{
    add near_dock
    del charged
}}
"""


def goal_terms(rule: str, permanent: bool, charged: bool):
    network = loads(SOURCE.format(rule=rule, permanent=" permanent" if permanent else ""))
    interpreter = Interpreter(network)
    _, delta2, _ = interpreter.terms(interpreter.initial_state(), {"charged": charged})
    return dict(zip((b.name for b in network.behaviors), delta2.tolist()))


@pytest.mark.parametrize("rule", ["mkc", "maes89"])
def test_an_achieved_permanent_goal_still_feeds_its_adder(rule):
    assert goal_terms(rule, permanent=False, charged=True)["dock"] == 0.0
    assert goal_terms(rule, permanent=True, charged=True)["dock"] == 70.0   # γ, as when wanted
    assert goal_terms(rule, permanent=True, charged=False) == goal_terms(rule, permanent=False, charged=False)


def test_an_achieved_permanent_goal_is_protected_under_maes89():
    assert goal_terms("maes89", permanent=True, charged=True)["wander"] == -50.0      # δ · (1 − G)
    assert goal_terms("mkc", permanent=True, charged=True)["wander"] == -50.0         # δ · W, W = 1
    assert goal_terms("mkc", permanent=False, charged=True)["wander"] == 0.0


def test_a_permanent_goal_is_still_achieved():
    network = loads(SOURCE.format(rule="mkc", permanent=" permanent"))
    interpreter = Interpreter(network)
    tick = interpreter.spread(interpreter.initial_state(), {"charged": True})
    assert tick.goals.tolist() == [0.0]
