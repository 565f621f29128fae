"""Rule ebn on the C backend: the compiled tick against the Python engine, byte for byte.

The conformance corpus runs the ebn cases on the C engine (`general`) with every other
variant (tests/test_conformance.py) and the random-network property does too
(tests/test_ebn_properties.py); here: `bnc run --backend c` against `--backend py` (the
tick backend `runtime.c_ebn.CEbnEngine`, planner included), the host calls in any order,
and what the C refuses.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import bndsl
from bndsl.cli.main import main
from bndsl.runtime import c_backend
from bndsl.runtime.interpreter import Interpreter

pytestmark = pytest.mark.skipif(not c_backend.available(), reason="no C compiler")

ROOT = Path(__file__).resolve().parent.parent
CORPUS = ROOT / "spec" / "conformance"


def run_both(capsys, tmp_path, arguments: list[str]) -> dict[str, tuple[str, list[str]]]:
    """stdout and the trace's tick and tree lines of `bnc run ARGUMENTS` on each backend."""
    found = {}
    for backend in ("py", "c"):
        trace = tmp_path / f"{backend}.jsonl"
        assert main(["run", *arguments, "--json", "--backend", backend, "--trace", str(trace)]) == 0
        found[backend] = (capsys.readouterr().out, trace.read_text().splitlines()[1:])
    return found


def test_bnc_run_on_the_c_backend_gives_the_python_trace(capsys, tmp_path) -> None:
    program = CORPUS / "ebn_exclusive" / "network.bn"
    both = run_both(capsys, tmp_path, [str(program), "--world", "symbolic", "--max-ticks", "6"])
    assert both["c"] == both["py"] and len(both["py"][1]) == 6


def test_a_planned_khepera_ebn_run_on_the_c_backend_gives_the_python_trace(capsys, tmp_path) -> None:
    program = ROOT / "examples" / "khepera_ebn.bn"
    both = run_both(capsys, tmp_path, [str(program), "--world", "khepera", "--plan", "--seed", "2",
                                       "--max-ticks", "25"])
    assert both["c"] == both["py"]
    assert any('"record": "tree"' in line for line in both["py"][1])


@settings(max_examples=10, deadline=None, suppress_health_check=list(HealthCheck))
@given(st.data())
def test_c_engine_calls_in_any_order_match_the_python_engine(data) -> None:
    """Spreads from the real state and from evaluated truths, forced commits of any
    executable behavior and the outputs of every running set: the same states, spreads and
    outputs from both backends."""
    name = data.draw(st.sampled_from(["ebn_drive_scan", "ebn_dorer", "ebn_exclusive", "ebn_negation"]))
    network = bndsl.load(CORPUS / name / "network.bn")
    py, c = Interpreter(network), Interpreter(network, backend="c")
    assert c.engine == "general"
    states = [py.initial_state(), c.initial_state()]
    records = [json.loads(line) for line in (CORPUS / name / "inputs.jsonl").read_text().splitlines() if line]
    for record in records[:6]:
        evaluated = data.draw(st.booleans())
        spreads = []
        for interpreter, state in zip((py, c), states):
            if evaluated:
                values, _ = interpreter.convert_inputs(record)
                truths, goals = py.evaluate(values, state.counts)
                spreads.append(interpreter.spread_evaluated(state, truths, goals, state.counts, values))
            else:
                spreads.append(interpreter.spread(state, record))
        a, b = spreads
        assert a.running == b.running and a.rounds == b.rounds and a.theta == b.theta
        for field in ("activation", "goal_activation", "executability", "thresholds", "truths", "goals"):
            assert getattr(a, field).tobytes() == getattr(b, field).tobytes(), field
        assert a.thresholds_after == b.thresholds_after and a.requested == b.requested
        choices = [None, a.winner, *np.flatnonzero(a.executable).tolist()]
        forced = data.draw(st.sampled_from(choices))
        results = [interpreter.commit(state, spread, forced) for interpreter, state, spread in zip((py, c), states, spreads)]
        assert results[0].running == results[1].running and results[0].outputs == results[1].outputs
        assert states[0].key() == states[1].key()


def test_the_c_ebn_engine_refuses_float_and_the_unrolled_loop(tmp_path, capsys) -> None:
    program = CORPUS / "ebn_dorer" / "network.bn"
    assert main(["compile", str(program), "-o", str(tmp_path), "--real", "float"]) == 2
    inputs = tmp_path / "in.jsonl"
    inputs.write_text("{}\n")
    assert main(["step", str(program), "--inputs", str(inputs), "--backend", "c", "--engine", "unrolled"]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and "ebn" in err


TWO_HANDS = """
network two_hands
params { rule = ebn }
resource left = 1
resource right = 1
sensor a_held
sensor b_held
sensor a_placed
sensor b_placed
goal a_placed importance 0.9
goal b_placed importance 0.6
behavior take_a { pre not a_held, not a_placed  add a_held  uses left }
behavior take_b { pre not b_held, not b_placed  add b_held  uses right }
behavior place_a { pre a_held  add a_placed  del a_held  uses left }
behavior place_b { pre b_held  add b_placed  del b_held  uses right }
behavior drop_a { pre a_held  del a_held  uses left }
"""
"""Two hands, a take and a place each: the first tick's running set takes both things."""


@pytest.mark.parametrize("score", [None, "paper"])
@pytest.mark.parametrize("name, breadth, depth", [("ebn_exclusive", 2, 5), ("two_hands", 2, 4), ("two_hands", 3, 3)])
def test_the_generated_ebn_planner_chooses_the_python_planners_path(name: str, breadth: int, depth: int, score):
    """NAME_plan on the symbolic model (the inputs held, effects on the counts) against
    `runtime.planner.Planner`: children by executability x activation, the first child's
    step the tick's whole running set (all its deletes, then all its adds)."""
    import dataclasses

    from planner_networks import symbolic_trees

    from bndsl import check_source, ir

    network = check_source(TWO_HANDS)[0] if name == "two_hands" else bndsl.load(CORPUS / name / "network.bn")
    network = dataclasses.replace(network, plan=ir.Plan(breadth=breadth, depth=depth, score=score,
                                                        transpositions=False))
    tree, path, nodes = symbolic_trees(network)
    assert path == tree.sequence and nodes == tree.nodes and nodes > 1


def test_a_host_world_model_predicts_the_running_set_like_the_python_planner():
    """NAME_plan with host callbacks: the first child's step reaches the model as
    predict_running with the whole set, any other child's as predict; a model that
    applies the effects so gives the Python planner's path and node count."""
    import ctypes
    import dataclasses

    from bndsl import check_source, ir
    from bndsl.runtime.forward_model import ForwardModel, Observation
    from bndsl.runtime.planner import Planner

    network = dataclasses.replace(check_source(TWO_HANDS)[0], plan=ir.Plan(breadth=2, depth=4, transpositions=False))
    interpreter = Interpreter(network)
    sets: list[tuple[int, ...]] = []

    class Model(ForwardModel):
        def initial(self):
            return tuple(network.init)

        def predict(self, state, behavior, controller):
            return tuple(interpreter.apply_effects(state, behavior).tolist())

        def predict_running(self, state, running, controller):
            sets.append(running)
            return tuple(interpreter.apply_running(state, running).tolist())

        def observe(self, state):
            return Observation({}, state)

    tree = Planner(interpreter, Model()).build(interpreter.initial_state())
    compiled = c_backend.CompiledNetwork(network)
    slots = [tuple(network.init)] * (network.plan.depth + 1)
    c_sets: list[tuple[int, ...]] = []
    predict_type = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_int, ctypes.c_int, ctypes.c_int)
    observe_type = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_int, ctypes.c_void_p, ctypes.POINTER(ctypes.c_int))
    running_type = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_int, ctypes.c_int, ctypes.POINTER(ctypes.c_int),
                                    ctypes.c_int)

    def predict(_context, source, target, behavior):
        slots[target] = tuple(interpreter.apply_effects(slots[source], behavior).tolist())

    def predict_running(_context, source, target, running, n):
        c_sets.append(tuple(running[i] for i in range(n)))
        slots[target] = tuple(interpreter.apply_running(slots[source], c_sets[-1]).tolist())

    def observe(_context, slot, _inputs, counts):
        for i, count in enumerate(slots[slot]):
            counts[i] = count

    class WorldModel(ctypes.Structure):
        _fields_ = [("context", ctypes.c_void_p), ("predicts_inputs", ctypes.c_int), ("predict", predict_type),
                    ("observe", observe_type), ("predict_running", running_type)]

    model = WorldModel(None, 0, predict_type(predict), observe_type(observe), running_type(predict_running))
    state, inputs, planner = compiled.buffer("state"), compiled.buffer("inputs"), compiled.buffer("planner")
    compiled.init(state)
    compiled.init_inputs(inputs)
    length = compiled.plan(planner, state, inputs, ctypes.addressof(model))
    assert sets and all(len(s) > 1 for s in sets) and c_sets == sets
    assert tuple(compiled.plan_step(planner, i) for i in range(length)) == tree.sequence
    assert compiled.plan_nodes(planner) == tree.nodes
