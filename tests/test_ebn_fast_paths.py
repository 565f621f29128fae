"""The numpy ebn engine's fast paths against their plain forms (spec/semantics.md section 14).

Each shortcut of the engine must give the bits of the path it replaces: the per-pattern
cache (`runtime.ebn_patterns`) against deriving every tick, the one-pass and the
slot-by-slot entry values of the absmax (`runtime.ebn_absmax`) against the behaviour-by-
behaviour reference, the accumulated goal sums against the loop from 0.0, and the grant
over the behaviors at or above the floor against the grant over the full stable order.
Networks are drawn from a seed; γ = δ and truths of 0.5 make equal-magnitude opposite
contributions, so the absmax's tie rule is reached.
"""

from __future__ import annotations

import numpy as np
import pytest

from bndsl import check_source
from bndsl.runtime import ebn_absmax, ebn_patterns
from bndsl.runtime.ebn import goal_activations_plain, grant_order
from bndsl.runtime.ebn_absmax import active_links, goal_activations, goal_sums
from bndsl.runtime.interpreter import Interpreter

SENSORS = 6


def drawn_network(seed: int, n_behaviors: int = 30, n_goals: int = 3, order: str = "synchronous"):
    """A random ebn network over inputs x0.. with negated preconditions, probabilities,
    degrees and resources; γ = δ so that opposite entries can be of equal magnitude."""
    rng = np.random.default_rng(seed)
    lines = ["network drawn", f"params {{ rule = ebn  gamma = 0.7  delta = 0.7  order = {order} }}",
             "resource r = 2", "resource w = 1"]
    lines += [f"input x{i} : real" for i in range(SENSORS)]
    lines += [f"sensor s{i} : truth = x{i}" for i in range(SENSORS)]
    lines += [f"goal g{j} = 1 importance {rng.choice([0.5, 1.0])}" for j in range(n_goals)]
    for k in range(n_behaviors):
        pre = sorted(set(rng.choice(SENSORS, 2).tolist()))
        pres = ", ".join(f"not s{s}" if rng.random() < 0.3 else f"s{s}" for s in pre)
        add = sorted(set(rng.choice(SENSORS, 2).tolist()) - set(pre))
        dele = sorted(set(rng.choice([s for s in range(SENSORS) if s not in add], 1).tolist()))
        adds = [f"s{s} prob 0.5" if rng.random() < 0.3 else f"s{s}" for s in add]
        adds.append(f"g{rng.integers(n_goals)}" + (f" degree s{rng.integers(SENSORS)}" if rng.random() < 0.3 else ""))
        uses = ["uses r", "uses w", "uses r * 2", "uses r, w"][k % 4]
        lines.append(f"behavior b{k} {{ pre {pres}  add {', '.join(adds)}  del s{dele[0]}  {uses} }}")
    net, diagnostics = check_source("\n".join(lines))
    assert net is not None, [d.message for d in diagnostics]
    return net


def drawn_inputs(rng: np.random.Generator, patterns: int) -> list[dict[str, float]]:
    """``patterns`` input patterns of 0, 1, 0.5 and random truths."""
    return [{f"x{i}": float(rng.choice([0.0, 1.0, 0.5, rng.uniform()])) for i in range(SENSORS)}
            for _ in range(patterns)]


def trace(interpreter: Interpreter, inputs: list[dict[str, float]], forget: bool) -> list[bytes]:
    """Every tick's running set, thresholds and activations as bytes; ``forget`` empties
    the pattern cache before each tick."""
    state, out = interpreter.initial_state(), []
    for values in inputs:
        if forget:
            interpreter.ebn._patterns._kept.clear()
        result = interpreter.tick(state, values)
        out.append(repr((result.running, result.rounds)).encode() + result.thresholds.tobytes()
                   + state.activation.tobytes() + state.goal_activation.tobytes() + result.executable.tobytes())
    return out


@pytest.mark.parametrize("seed", [1, 2])
@pytest.mark.parametrize("trial", [ebn_patterns.TRIAL, 0])
def test_the_pattern_cache_gives_the_bits_of_deriving_every_tick(seed: int, trial: int, monkeypatch) -> None:
    """``trial`` 0: every new pattern first gets the one-tick layout, the carrying
    entries' own when it comes again."""
    monkeypatch.setattr(ebn_patterns, "TRIAL", trial)
    net = drawn_network(seed)
    inputs = drawn_inputs(np.random.default_rng(seed), 8) * 4        # patterns repeat
    cached = Interpreter(net, engine="numpy")
    assert trace(cached, inputs, forget=False) == trace(Interpreter(net, engine="numpy"), inputs, forget=True)
    assert cached.ebn._patterns.misses <= 8           # the repeats were served from the cache


@pytest.mark.parametrize("n_goals", [1, 3])
@pytest.mark.parametrize("one_pass, repeated", [(True, True), (True, False), (False, True), (False, False)])
def test_every_absmax_pass_agrees_with_the_plain_spread(n_goals: int, one_pass: bool, repeated: bool,
                                                        monkeypatch) -> None:
    """One pass or slot by slot; the factors repeated per goal or broadcast."""
    monkeypatch.setattr(ebn_absmax, "BLOCK_CELLS", 10**9 if one_pass else 0)
    monkeypatch.setattr(ebn_absmax, "EXPAND_CELLS", 10**9 if repeated else 0)
    rng = np.random.default_rng(n_goals)
    interpreter = Interpreter(drawn_network(10 + n_goals, n_goals=n_goals), engine="numpy")
    engine, state, ties = interpreter.ebn, interpreter.initial_state(), 0
    links = engine.links
    for values in drawn_inputs(rng, 25):
        converted, _ = interpreter.convert_inputs(values)
        truths, _ = interpreter.evaluate(converted, state.counts)
        terms = links.goal_terms(truths, engine.strengths(converted, truths))
        factor, ex = links.link_factors(truths)
        plain = goal_activations_plain(links, terms, state.goal_activation, factor, ex)
        for keep_idle in (True, False):
            fast = goal_activations(links, terms, state.goal_activation, factor, ex,
                                    active_links(links, factor, ex, keep_idle))
            assert fast.tobytes() == plain.tobytes()
        magnitudes = np.abs(plain[plain != 0.0])
        ties += len(magnitudes) - len(np.unique(magnitudes))
        interpreter.tick(state, values)
    assert ties > 0                     # equal magnitudes were reached


def test_accumulated_goal_sums_are_the_loop_from_zero() -> None:
    rng = np.random.default_rng(3)
    for n_goals in (0, 1, 2, 5):
        per_goal = rng.choice([0.0, -0.0, 0.25, -0.25, 1e-300, rng.uniform(-1, 1)], size=(40, n_goals))
        per_goal[0] = -0.0
        loop = np.zeros(40)
        for g in range(n_goals):
            loop = loop + per_goal[:, g]
        assert goal_sums(per_goal).tobytes() == loop.tobytes()


def test_the_grant_over_the_candidates_is_the_grant_over_the_full_order() -> None:
    interpreter = Interpreter(drawn_network(5, n_behaviors=40), engine="numpy")
    engine = interpreter.ebn
    rng = np.random.default_rng(5)
    for _ in range(200):
        value = rng.choice([0.0, -0.0, 0.005, 0.01, 0.3, 0.8, -0.4, rng.uniform(-1, 1)], size=40)
        thresholds = rng.choice([0.8, 0.3, 1e-5], size=2).tolist()
        full = np.argsort(-value, kind="stable").tolist()
        order, values = grant_order(value)
        assert order == full[:len(order)] and values is value
        assert all(v < 0.01 for v in value[full[len(order):]].tolist())
        assert engine._grant(order, values, thresholds) == engine._grant(full, value.tolist(), thresholds)
