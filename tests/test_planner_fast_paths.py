"""The planner's fast paths give what the checked paths give.

`Interpreter.trusted_values` / `Interpreter.controller(trusted=True)` skip input checks
for a forward model's own readings, and `rank_executable` ranks with the one selection rule
over Python lists; both exist only for speed (spec/khepera.md section 6), so they must
agree exactly with a plain statement of what they replace.
"""

from __future__ import annotations

import random
from pathlib import Path

import numpy as np

import bndsl
from bndsl.runtime.interpreter import Interpreter
from bndsl.runtime.selection import TIE_TOLERANCE
from bndsl.runtime.planner import rank_executable
from bndsl.runtime.worlds.khepera_host import KheperaHost

EXAMPLE = Path(__file__).resolve().parent.parent / "examples" / "khepera.bn"


def select_winner(activation: np.ndarray, candidates: np.ndarray) -> int:
    """spec/semantics.md section 6 in numpy: the first candidate within 1e-9 relative of
    the largest."""
    best = activation[candidates].max()
    near = (activation >= best - TIE_TOLERANCE * best) & candidates
    return int(near.argmax())


def reference_rank(activation: np.ndarray, executable: np.ndarray, limit: int) -> list[int]:
    """The ranking as the planner's specification states it: `select_winner` again and again."""
    remaining = executable.copy()
    ranked: list[int] = []
    while len(ranked) < limit and remaining.any():
        winner = select_winner(activation, remaining)
        ranked.append(winner)
        remaining[winner] = False
    return ranked


def test_rank_executable_matches_select_winner_with_ties() -> None:
    rng = random.Random(5)
    for _ in range(3000):
        n = rng.randint(1, 7)
        pool = [0.0, 1.0, 2.5, 2.5 * (1 + 5e-10), 2.5 * (1 - 5e-10), 3.0, rng.uniform(0, 5)]
        activation = np.array([rng.choice(pool) for _ in range(n)])
        executable = np.array([rng.random() < 0.6 for _ in range(n)])
        limit = rng.randint(1, 4)
        assert rank_executable(activation, executable, limit) == reference_rank(activation, executable, limit)


def test_trusted_inputs_equal_converted_inputs_along_a_run() -> None:
    network = bndsl.load(EXAMPLE)
    interpreter = Interpreter(network)
    host = KheperaHost(network)
    host.reset(3)
    model = host.forward_model()
    assert model.trusted_inputs
    controllers = [(interpreter.controller(b, trusted=True), b) for b in range(len(network.behaviors))]
    state = model.initial()
    for tick in range(300):
        inputs = model.observe(state).inputs
        converted, overrides = interpreter.convert_inputs(inputs)
        trusted = interpreter.trusted_values(inputs)
        assert not overrides
        assert [tuple(v) if isinstance(v, list) else v for v in trusted] == list(converted)
        assert [type(v) for v in trusted if not isinstance(v, list)] == \
            [type(v) for v in converted if not isinstance(v, tuple)]
        for controller, behavior in controllers:
            assert controller(inputs) == interpreter.outputs(behavior, inputs)
        controller, behavior = controllers[tick % len(controllers)]
        state = model.predict(state, behavior, controller)

def test_untrusted_controller_still_validates() -> None:
    network = bndsl.load(EXAMPLE)
    interpreter = Interpreter(network)
    controller = interpreter.controller(0)
    try:
        controller({"ir": [0.0] * 8})
    except ValueError:
        return
    raise AssertionError("missing inputs were not reported")
