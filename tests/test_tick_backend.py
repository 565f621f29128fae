"""The tick backend protocol's `select`, `restore` and `save` (runtime/tick_backend.py) on
every engine variant of both backends: the selection rule agrees with the Python one and
with each tick's own winner, and the working state goes in and out unchanged."""

from __future__ import annotations

import json
import random
from pathlib import Path

import numpy as np
import pytest

import bndsl
from bndsl.runtime import c_backend, selection
from bndsl.runtime.interpreter import Interpreter
from bndsl.runtime.tick_backend import ENGINES, check_engine

CORPUS = Path(__file__).resolve().parent.parent / "spec" / "conformance"
CASES = ("ties", "chain_maes89", "state_counts", "khepera", "ebn_dorer")


def variants():
    for name in CASES:
        rule = bndsl.load(CORPUS / name / "network.bn").params.rule
        for backend, engines in ENGINES.items():
            for engine in engines:
                try:
                    check_engine(backend, engine, rule)
                except ValueError:
                    continue
                marks = [] if backend == "py" or c_backend.available() else [pytest.mark.skip(reason="no C compiler")]
                yield pytest.param(name, backend, engine, marks=marks, id=f"{name}-{backend}-{engine}")


def case(name: str, backend: str, engine: str):
    network = bndsl.load(CORPUS / name / "network.bn")
    lines = (CORPUS / name / "inputs.jsonl").read_text().splitlines()
    return Interpreter(network, backend=backend, engine=engine), [json.loads(line) for line in lines if line.strip()]


def same_state(a, b) -> None:
    assert type(a) is type(b)
    assert a.activation.tolist() == b.activation.tolist()
    assert a.theta == b.theta and a.tick == b.tick and a.counts.tolist() == b.counts.tolist()
    for extra in ("goal_activation", "thresholds"):      # rule ebn's
        if hasattr(a, extra):
            assert getattr(a, extra).tolist() == getattr(b, extra).tolist()


@pytest.mark.parametrize("name, backend, engine", list(variants()))
def test_save_gives_back_what_was_restored_and_a_spread_with_nothing_committed(name, backend, engine) -> None:
    interpreter, records = case(name, backend, engine)
    tick_backend = interpreter.backend
    with pytest.raises(ValueError):
        tick_backend.save()
    state = interpreter.initial_state()
    for inputs in records:
        before = state.copy()
        tick_backend.restore(state)
        same_state(tick_backend.save(), before)
        values, _ = interpreter.convert_inputs(inputs)
        tick_backend.evaluate(values, state.counts)           # perception leaves the working state
        same_state(tick_backend.save(), before)
        spread = interpreter.spread(state, inputs)
        same_state(state, before)                             # the caller's state is never written
        same_state(tick_backend.save(), interpreter.successor(state, spread, None))
        interpreter.commit(state, spread, spread.winner)


@pytest.mark.parametrize("name, backend, engine", [v for v in variants() if "ebn" not in v.id])
def test_select_is_the_tick_winner_and_the_python_rule(name, backend, engine) -> None:
    interpreter, records = case(name, backend, engine)
    select = interpreter.backend.select
    state = interpreter.initial_state()
    for inputs in records:
        spread = interpreter.spread(state, inputs)
        executable = np.flatnonzero(spread.executable).tolist()
        values = spread.activation[executable].tolist()
        assert select(executable, values, spread.theta) == spread.winner
        assert select(executable, values) == selection.select(executable, values)
        interpreter.commit(state, spread, spread.winner)
    generator = random.Random(7)
    behaviors = len(interpreter.behavior_names)
    for _ in range(200):
        candidates = sorted(generator.sample(range(behaviors), generator.randint(0, behaviors)))
        top = generator.choice((1.0, 3.5, 1e6))
        # ties within and just outside the tolerance, zeros, and values below theta
        values = [generator.choice((top, top * (1 - 5e-10), top * (1 - 2e-9), 0.0, top / 2)) for _ in candidates]
        theta = generator.choice((-np.inf, 0.0, top / 2, top))
        assert select(candidates, values, theta) == selection.select(candidates, values, theta)


def test_the_planner_ranks_with_the_backend_select() -> None:
    """`rank` applies the chooser it is given, so a planner over the C backend ranks by C's rule."""
    calls = []

    def chooser(candidates, values):
        calls.append(list(candidates))
        return selection.select(candidates, values)
    assert selection.rank([0, 2, 5], [1.0, 3.0, 2.0], 2, chooser) == [2, 5]
    assert calls == [[0, 2, 5], [0, 5]]


SENSING = """\
network sensing
input x : real
input y : real
sensor hand_empty
sensor far   = x > 2
sensor clear = y < 1 and not far
goal done = 1 - x / 10
output speed : real = 0
output fast  : bool = false
behavior move {
    pre hand_empty
    add done
    do {
        speed = if clear then x else if hand_empty then y / 3 else 0.1
        fast  = far
    }
}
behavior wait {
    pre clear
    do { speed = 0 }
}
"""


@pytest.mark.parametrize("real", [None, "float"])
def test_a_do_block_computing_its_own_sensors_gives_the_outputs_of_the_evaluated_ones(real) -> None:
    """A controller's call (no truths) computes only the sensors its block reads, and
    those they read; the outputs are the block's on the evaluated truths, bit for bit."""
    interpreter = Interpreter(bndsl.loads(SENSING, "sensing.bn"), backend="py", real=real)
    generator = random.Random(3)
    records = [{"x": generator.choice((0.0, 1.5, 2.0, 3.0, -0.0, float("inf"))), "y": generator.uniform(-1, 3),
                "hand_empty": generator.randint(0, 2)} for _ in range(60)]
    records += case("khepera", "py", "numpy")[1]
    khepera = Interpreter(bndsl.load(CORPUS.parent.parent / "examples" / "khepera.bn"), backend="py", real=real)
    for inputs in records:
        it = khepera if "ir" in inputs else interpreter
        values, overrides = it.convert_inputs(inputs)
        counts = it.initial_state().counts
        for index, count in overrides.items():
            counts[index] = count
        truths = it.backend.evaluate(values, counts)[0]
        for behavior in range(len(it.behavior_names)):
            alone = it.backend.outputs(behavior, values, counts)
            given = it.backend.outputs(behavior, values, counts, truths)
            assert repr(alone) == repr(given)
    assert interpreter.backend._do_sensing[0] is not None and khepera.backend._do_sensing[3] is not None
