"""`runtime.Agent`, the embedding API: by name in, by name out, same ticks as the interpreter."""

from __future__ import annotations

from pathlib import Path

import pytest

import bndsl
from bndsl.runtime import Agent, Interpreter

ROOT = Path(__file__).resolve().parent.parent
CHAIN = (ROOT / "spec" / "conformance" / "chain" / "network.bn").read_text()
DARK = {"ir": [0.0] * 8, "light": [480.0] * 8, "battery": 300.0, "light_dist": 900.0, "in_area": False}


def test_an_agent_from_a_file_steps_by_name():
    agent = Agent(ROOT / "examples" / "khepera.bn")
    step = agent.step(DARK)
    assert step.tick == 1
    assert step.selected in step.activation and step.selected in step.executable
    assert set(step.outputs) == {"left", "right", "charge"}
    assert set(step.goals) == {"full_battery", "not_zero_battery"}
    assert step.goals["not_zero_battery"] == 1.0


def test_an_agent_ticks_exactly_like_the_interpreter():
    network = bndsl.load(ROOT / "examples" / "khepera.bn")
    agent, it = Agent(network), Interpreter(network)
    state = it.initial_state()
    for battery in (300.0, 600.0, 900.0):
        inputs = {**DARK, "battery": battery}
        step, result = agent.step(inputs), it.tick(state, inputs)
        assert step.activation == dict(zip(it.behavior_names, result.activation.tolist()))
        assert step.selected == (None if result.selected is None else it.behavior_names[result.selected])


def test_state_propositions_forcing_and_reset():
    agent = Agent.from_source(CHAIN, "chain.bn")
    first = agent.step({})
    assert first.executable == ("first",)
    with pytest.raises(ValueError, match="not executable"):
        agent.step({}, forced="second")
    forced = agent.step({}, forced="first")
    assert forced.selected == "first"
    assert forced.result.forced == (forced.result.winner != 0)   # forced only if the network chose otherwise
    assert agent.state.activation[0] == 0.0 and agent.state.theta == 45.0
    moved = agent.step({"start": False, "p1": True})
    assert moved.executable == ("second",)
    agent.reset()
    assert agent.state.tick == 0 and agent.state.counts.tolist() == [1, 0, 0, 0]


def test_a_program_with_errors_raises_check_failed():
    with pytest.raises(bndsl.CheckFailed):
        Agent.from_source("network broken\nbehavior b { pre missing }\n")
