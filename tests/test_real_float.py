"""`--real float`: the interpreter's float32 engine and the generated float C give the same bytes.

Every conformance case runs in float on the Python backend's numpy engine and on both C
loops (the written-out one where the rule has it); the trace lines must be identical, every
number in them a float32 value widened to double (so the float path really ran in float),
and some case's float trace must differ from its double trace (so precision is visible in
the corpus).  The engine that cannot honour float is a one-line usage error.
"""

from __future__ import annotations

import json
import math
import struct

import pytest

import bndsl
from bndsl import reals, rules
from bndsl.runtime.backends import check_engine, unavailable_reason
from bndsl.runtime.interpreter import Interpreter
from bndsl.runtime.trace import format_record, run_trace
from test_conformance import CASES, load_case

needs_c = pytest.mark.skipif(unavailable_reason("c") is not None, reason=str(unavailable_reason("c")))
FLOAT_CASES = [name for name in CASES if not rules.is_ebn(load_case(name)[0].params.rule)]
"""Rule ebn runs in double only."""
EBN_CASE = next(name for name in CASES if name not in FLOAT_CASES)


def python_lines(network, inputs, real: str = reals.FLOAT) -> list[str]:
    return [format_record(r) for r in run_trace(network, inputs, real=real)]


def numbers(line: str) -> list[float]:
    record = json.loads(line)
    values = [record["theta"], *record["activation"].values()]
    values += [v for v in record["outputs"].values() if isinstance(v, float)]
    return values


def is_float32(x: float) -> bool:
    return math.isnan(x) or struct.unpack("<f", struct.pack("<f", x))[0] == x


@needs_c
@pytest.mark.parametrize("name", FLOAT_CASES)
def test_float_traces_of_python_and_c_are_the_same_bytes(name: str):
    from bndsl.runtime.c_backend import run_trace_lines

    network, inputs, _ = load_case(name)
    expected = python_lines(network, inputs)
    assert all(is_float32(x) for line in expected for x in numbers(line)), "a number is not a float32"
    engines = ["general"] + (["unrolled"] if rules.get(network.params.rule).written_out else [])
    for engine in engines:
        got = list(run_trace_lines(network, inputs, engine=engine, real=reals.FLOAT))
        assert got == expected, f"{name}: C engine {engine} differs from the interpreter in float"


def test_float_changes_some_trace_of_the_corpus():
    changed = []
    for name in FLOAT_CASES:
        network, inputs, _ = load_case(name)
        if python_lines(network, inputs) != python_lines(network, inputs, reals.DOUBLE):
            changed.append(name)
    assert "khepera_recording" in changed


def test_engines_that_compute_in_double_refuse_float(capsys):
    from bndsl.cli.main import main

    network, _, _ = load_case("chain")
    with pytest.raises(ValueError, match="engine `compiled` of backend `py` computes in double only"):
        Interpreter(network, engine="compiled", real="float")
    with pytest.raises(ValueError, match="computes in double only"):
        check_engine("py", "compiled", None, "float")
    check_engine("py", "numpy", None, "float")
    check_engine("c", "unrolled", "mkc", "float")
    assert Interpreter(network, real="float").engine == "numpy"
    case = "spec/conformance/chain/"
    assert main(["step", case + "network.bn", "--inputs", case + "inputs.jsonl", "--engine", "compiled",
                 "--real", "float"]) == 2
    ebn = f"spec/conformance/{EBN_CASE}/"
    assert main(["step", ebn + "network.bn", "--inputs", ebn + "inputs.jsonl", "--real", "float"]) == 2
    assert [line for line in capsys.readouterr().err.splitlines() if line.startswith("bnc:")] == [
        "bnc: error: engine `compiled` of backend `py` computes in double only (with --real float: numpy)",
        "bnc: error: rule `ebn` runs in double only (no --real float)"]


def test_rounding_to_float32_is_cs_conversion():
    assert reals.to_float32(0.1) == 0.10000000149011612
    assert reals.to_float32(1e39) == math.inf and reals.to_float32(-1e39) == -math.inf
    assert reals.to_float32(reals.FLOAT_MAX) == reals.FLOAT_MAX
    assert reals.to_float32(1 + 2**-24) == 1.0                       # a tie goes to even
    assert reals.to_float32(1 + 3 * 2**-24) == 1 + 2**-22
    assert math.isnan(reals.to_float32(math.nan))
    with pytest.raises(ValueError, match="unknown real type"):
        reals.rounding("half")


def test_float_inputs_and_weights_are_rounded_once_and_kept_in_float32():
    network = bndsl.load("spec/conformance/chain_maes89/network.bn")
    interpreter = Interpreter(network, real="float")
    assert interpreter.topology.precondition_weight.dtype.name == "float32"
    weights = rules.get("maes89").weights_in(interpreter.topology.plan, network.params, reals.FLOAT)
    assert all(is_float32(w) for w in weights.pre + weights.forward + weights.backward)
    state = interpreter.initial_state()
    assert state.activation.dtype.name == "float32" and type(state.theta).__name__ == "float32"


@needs_c
def test_bnc_compile_real_float_writes_float_c(tmp_path):
    from bndsl.cli.main import main

    assert main(["compile", "examples/khepera.bn", "-o", str(tmp_path), "--real", "float"]) == 0
    header = (tmp_path / "khepera.h").read_text()
    source = (tmp_path / "khepera.c").read_text()
    assert "typedef float khepera_real;" in header and "float left;" in header
    assert "1e-9f * best" in source and "#define KHEPERA_PHI 20.0f" in source


def test_the_agent_runs_in_float():
    from bndsl import Agent

    agent = Agent("spec/conformance/chain/network.bn", real="float")
    assert agent.interpreter.real == "float" and agent.state.activation.dtype.name == "float32"
    network, inputs, _ = load_case("chain")
    selected = [agent.step(record).selected for record in inputs]
    assert selected == [json.loads(line)["selected"] for line in python_lines(network, inputs)]
