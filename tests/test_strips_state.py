"""`params { state = strips }`: add sets true, delete sets false, in the world, the model
and the breadth-first optimum alike (against the counting default)."""

from __future__ import annotations

from bndsl import loads
from bndsl.runtime.interpreter import Interpreter
from bndsl.runtime.runner import run
from bndsl.runtime.worlds.symbolic import SymbolicWorld, shortest_plan

# `fill` adds `full` twice over; `spill` deletes it once.  Counting, one spill leaves the
# jug full; under STRIPS it is empty, so `pour` (which needs it empty) can run.
SOURCE = """
network jug
params {{ state = {state} }}
sensor full
sensor empty
sensor poured
goal poured
init {{ empty }}
behavior fill {{
    pre empty
    add full
}}
behavior refill {{
    pre full
    add full, poured
    del empty
}}
behavior spill {{
    pre full
    add empty
    del full
}}
"""


def network(state: str):
    return loads(SOURCE.format(state=state))


def test_add_sets_and_delete_clears_under_strips():
    strips, counts = Interpreter(network("strips")), Interpreter(network("counts"))
    start = (1, 1, 0)                                    # full, empty, poured: counts of both
    assert strips.apply_effects(start, "refill").tolist() == [1, 0, 1]
    assert counts.apply_effects(start, "refill").tolist() == [2, 0, 1]
    assert strips.apply_effects((1, 0, 1), "spill").tolist() == [0, 1, 1]
    assert counts.apply_effects((2, 0, 1), "spill").tolist() == [1, 1, 1]


def test_the_world_and_the_optimum_use_the_declared_semantics():
    for state in ("strips", "counts"):
        net = network(state)
        world = SymbolicWorld(net)
        world.reset(0)
        for behavior in ("fill", "refill", "spill"):
            world.act({}, net.behavior_index(behavior))
        full = world.counts[net.sensor_index("full")]
        assert full == (0 if state == "strips" else 1)
    net = network("strips")
    assert [net.behaviors[b].name for b in shortest_plan(Interpreter(net), net.init)] == ["fill", "refill"]
    record = run(net, SymbolicWorld(net), planning=True, max_ticks=20)
    assert record.achieved and record.sequence == ["fill", "refill"]


def test_default_is_counting():
    assert network("counts").params.state == "counts"
    assert loads("network n\nsensor p\ngoal p\nbehavior b {\n    add p\n}\n").params.state == "counts"
