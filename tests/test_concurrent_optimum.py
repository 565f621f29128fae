"""The symbolic world's concurrent optimum under rule ebn (spec/planner.md section 6): the
fewest ticks when a tick may run any set of executable behaviors whose resources fit
together, the set applied as `Interpreter.apply_running` applies a running set.  Small
domains whose answers are worked out by hand, an independent brute-force search on random
networks, and the bound's message."""

from __future__ import annotations

import itertools
import json
import random
from collections import deque

import numpy as np
import pytest

from test_plan_ebn_views import FETCH_AND_WATCH   # optimum 3; approach + look, then grab: 2 ticks

from bndsl import check_source, ir
from bndsl.cli.main import main
from bndsl.runtime.interpreter import Interpreter
from bndsl.runtime.worlds import symbolic
from bndsl.runtime.worlds.symbolic import (SearchBoundExceeded, SymbolicWorld, running_sets,
                                           shortest_concurrent_plan, shortest_plan)


def network(text: str) -> ir.Network:
    net, diagnostics = check_source(text)
    assert net is not None, [d.message for d in diagnostics]
    return net


def optima(text: str) -> dict:
    return SymbolicWorld(network(text)).optimum()


TWO_GOALS = """
network two_goals
params {{ rule = ebn }}
resource wheels = {units}
sensor left_done
sensor right_done
goal left_done importance 1
goal right_done importance 1
behavior left {{ add left_done  uses wheels }}
behavior right {{ add right_done  uses wheels }}
"""
"""Two behaviors on one resource: with one unit they take a tick each, with two one tick."""


def test_fetch_and_watch_looks_while_it_approaches() -> None:
    found = optima(FETCH_AND_WATCH)
    assert (found["optimum"], found["optimal_sequence"]) == (3, ["approach", "grab", "look"])
    assert found["concurrent_optimum"] == 2
    assert found["concurrent_optimal_sequence"] == [["approach", "look"], ["grab"]]
    assert "concurrent_optimum_unknown" not in found


@pytest.mark.parametrize("units, ticks", [(1, 2), (2, 1)])
def test_behaviors_share_a_resource_only_as_far_as_its_units_go(units: int, ticks: int) -> None:
    found = optima(TWO_GOALS.format(units=units))
    assert found["optimum"] == 2 and found["concurrent_optimum"] == ticks
    if units == 2:
        assert found["concurrent_optimal_sequence"] == [["left", "right"]]


def test_a_behavior_claiming_every_unit_runs_alone() -> None:
    found = optima("""
network greedy
params { rule = ebn }
resource wheels = 2
sensor a_done
sensor b_done
goal a_done importance 1
goal b_done importance 1
behavior a { add a_done  uses wheels * 2 }
behavior b { add b_done  uses wheels }
""")
    assert found["concurrent_optimum"] == 2


def test_every_delete_comes_before_every_add() -> None:
    # `use` deletes `fuel`, the precondition of both; together they both run on the old state,
    # in sequence only `keep` then `use` works.  `spill` deletes `clean` while `mop` adds it:
    # in one set the add wins, in sequence `spill` must come first.
    found = optima("""
network order
params { rule = ebn }
sensor fuel
sensor moved
sensor lit
sensor clean
sensor spilt
init { fuel }
goal moved importance 1
goal lit importance 1
goal clean importance 1
goal spilt importance 1
behavior use { pre fuel  add moved  del fuel }
behavior keep { pre fuel  add lit }
behavior spill { add spilt  del clean }
behavior mop { add clean }
""")
    assert found["optimum"] == 4
    assert found["concurrent_optimum"] == 1
    assert found["concurrent_optimal_sequence"] == [["use", "keep", "spill", "mop"]]


def test_counts_fall_once_per_deleting_behavior() -> None:
    two_hands = """
network hands
params { rule = ebn }
sensor hand
sensor cup
sensor pen
init { hand * 2 }
goal cup importance 1
goal pen importance 1
behavior take_cup { pre hand  add cup  del hand }
behavior take_pen { pre hand  add pen  del hand }
behavior put_down { pre cup  add hand  del cup }
"""
    found = optima(two_hands)
    assert found["concurrent_optimum"] == 1
    assert found["concurrent_optimal_sequence"] == [["take_cup", "take_pen"]]
    world = SymbolicWorld(network(two_hands))
    world.act({}, 0, (0, 1))
    assert world.counts == (0, 1, 1)             # both hands used, as the world runs that set


def test_without_concurrency_a_tick_runs_one_behavior() -> None:
    found = optima(FETCH_AND_WATCH.replace("params { rule = ebn }", "params { rule = ebn  concurrent = false }"))
    assert found["optimum"] == found["concurrent_optimum"] == 3


def test_unreachable_goals_and_goals_that_already_hold() -> None:
    # under strips the adds saturate, so the two reachable states are exhausted (counts
    # would grow without end and meet the bound instead)
    found = optima("""
network never
params { rule = ebn  state = strips }
sensor p
sensor q
goal q importance 1
behavior b { add p }
""")
    assert found["concurrent_optimum"] is None and found["concurrent_optimal_sequence"] is None
    assert "concurrent_optimum_unknown" not in found
    held = optima(FETCH_AND_WATCH + "init { holding, seen }\n")
    assert held["concurrent_optimum"] == 0 and held["concurrent_optimal_sequence"] == []


def test_single_winner_rules_report_no_concurrent_optimum() -> None:
    found = optima(TWO_GOALS.format(units=1).replace("params { rule = ebn }\nresource wheels = 1\n", "")
                   .replace("  uses wheels", "").replace(" importance 1", ""))
    assert found["optimum"] == 2 and not any(key.startswith("concurrent") for key in found)


def test_the_sets_are_enumerated_iteratively_and_charged() -> None:
    steps = []
    sets = list(running_sets(list(range(3)), [((0, 1),), ((0, 1),), ()], [1], spend=steps.append))
    assert sets == [(0, 2), (0,), (1, 2), (1,), (2,)]
    assert sum(steps) == 6                       # each look at a behavior costs a step
    many = running_sets(list(range(5000)), [()] * 5000, [])
    assert next(many) == tuple(range(5000))      # no recursion limit on big networks


def brute_force(interpreter: Interpreter, net: ir.Network) -> int | None:
    """Breadth-first search over every subset, by itertools, checking the units directly."""
    start = tuple(net.init)
    seen, queue = {start: 0}, deque([start])
    while queue:
        state = queue.popleft()
        truths, goals = interpreter.evaluate((), np.array(state, dtype=np.int64))
        if not goals.any():
            return seen[state]
        executable = np.flatnonzero(interpreter.executable(truths)).tolist()
        for size in range(1, len(executable) + 1):
            for subset in itertools.combinations(executable, size):
                used = [0] * len(net.resources)
                for k in subset:
                    for r, n in net.behaviors[k].uses:
                        used[r] += n
                if any(u > r.units for u, r in zip(used, net.resources)):
                    continue
                successor = tuple(interpreter.apply_running(state, subset).tolist())
                if successor not in seen:
                    seen[successor] = seen[state] + 1
                    queue.append(successor)
    return None


def random_network(rng: random.Random, index: int) -> str:
    props = [f"p{i}" for i in range(4)]
    lines = [f"network random_{index}", "params { rule = ebn  state = strips }",   # 16 states: both searches end
             "resource wheels = 2", "resource arm = 1", *(f"sensor {p}" for p in props)]
    lines += [f"goal {p} importance 1" for p in rng.sample(props, 2)]
    for b in range(5):
        pre = rng.sample(props, rng.randint(0, 1))
        add = rng.sample(props, rng.randint(1, 2))
        delete = [p for p in rng.sample(props, rng.randint(0, 1)) if p not in add]
        uses = rng.choice(["", "uses wheels", "uses wheels * 2", "uses arm", "uses wheels, arm"])
        body = (f"pre {', '.join(pre)}  " if pre else "") + f"add {', '.join(add)}  " + \
               (f"del {', '.join(delete)}  " if delete else "") + uses
        lines.append(f"behavior b{b} {{ {body} }}")
    return "\n".join(lines) + "\n"


def test_random_networks_agree_with_a_brute_force_search_and_never_exceed_the_optimum() -> None:
    rng = random.Random(7)
    compared = 0
    for index in range(40):
        net = network(random_network(rng, index))
        interpreter = Interpreter(net)
        best = shortest_concurrent_plan(interpreter, net.init)
        expected = brute_force(interpreter, net)
        assert (None if best is None else len(best)) == expected
        single = shortest_plan(interpreter, net.init)
        if single is not None:
            assert best is not None and len(best) <= len(single)
        if best:
            compared += 1
            state = tuple(net.init)                # the sequence replays: executable, fits, reaches
            for running in best:
                truths, _ = interpreter.evaluate((), np.array(state, dtype=np.int64))
                assert all(interpreter.executable(truths)[k] for k in running)
                state = tuple(interpreter.apply_running(state, running).tolist())
            assert not interpreter.evaluate((), np.array(state, dtype=np.int64))[1].any()
    assert compared >= 20


def test_the_bound_ends_the_search_with_a_message(tmp_path, capsys, monkeypatch) -> None:
    interpreter = Interpreter(network(TWO_GOALS.format(units=2)))
    with pytest.raises(SearchBoundExceeded, match="bound of 3 steps"):
        shortest_concurrent_plan(interpreter, (0, 0), max_steps=3)
    monkeypatch.setattr(symbolic, "CONCURRENT_STEPS", 3)
    source = tmp_path / "two.bn"
    source.write_text(TWO_GOALS.format(units=2))
    assert main(["run", str(source), "--world", "symbolic", "--json"]) == 0
    summary = json.loads(capsys.readouterr().out.splitlines()[-1])
    assert summary["optimum"] == 2 and summary["concurrent_optimum"] is None
    assert summary["concurrent_optimum_unknown"].startswith("not computed: the breadth-first search over "
                                                            "running sets reached its bound of 3 steps")
    assert main(["run", str(source), "--world", "symbolic"]) == 0
    assert "fewest ticks with concurrent sets not computed" in capsys.readouterr().out
    monkeypatch.setattr(symbolic, "CONCURRENT_STEPS", 1_000_000)
    monkeypatch.setattr(symbolic, "CONCURRENT_STATES", 1)
    with pytest.raises(SearchBoundExceeded, match="bound of 1 states"):
        shortest_concurrent_plan(interpreter, (0, 0))
