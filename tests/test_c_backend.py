"""The C backend against the interpreter: examples, random networks, names, numbers, errors.

Every compiled artifact is cached by content (`runtime.c_backend.build`) in one directory
per test session, so a network is compiled once however many tests use it.  Traces are
compared as the conformance runner does (selections, rounds and names exactly, floats
within 1e-9 relative: the interpreter's small-network kernel adds in another order than its
numpy path, which the C code follows addition for addition).
"""

from __future__ import annotations

import json
import math
import random
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from example_files import C_EXAMPLES, has_c_engine
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

import bndsl
from bndsl import codegen, ir, rules
from bndsl.runtime import c_backend
from bndsl.runtime.trace import format_record, run_trace

pytestmark = pytest.mark.skipif(not c_backend.available(), reason="no C compiler")

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = C_EXAMPLES
R, B = ir.REAL_T, ir.BOOL_T


@pytest.fixture(scope="session", autouse=True)
def session_cache(tmp_path_factory):
    import os

    previous = os.environ.get("BNDSL_CACHE")
    os.environ["BNDSL_CACHE"] = str(tmp_path_factory.mktemp("c-cache"))
    yield
    if previous is None:
        os.environ.pop("BNDSL_CACHE", None)
    else:
        os.environ["BNDSL_CACHE"] = previous


def random_records(network: ir.Network, seed: int, ticks: int) -> list[dict]:
    """Inputs that cross the example thresholds often; some set state propositions."""
    rng = random.Random(seed)
    states = [s.name for s in network.sensors if s.is_state]
    records = []
    for _ in range(ticks):
        record = {}
        for i in network.inputs:
            def one():
                if i.type.base == ir.BOOL:
                    return rng.random() < 0.5
                return rng.choice([rng.uniform(0, 1100), float(rng.randint(0, 1000)), rng.randint(0, 1000)])
            record[i.name] = [one() for _ in range(i.type.size)] if i.type.size else one()
        for name in states:
            if rng.random() < 0.2:
                record[name] = rng.choice([True, False, rng.randint(0, 3)])
        records.append(record)
    return records


def close(a, b) -> bool:
    if isinstance(a, (bool, str)) or isinstance(b, (bool, str)) or a is None or b is None:
        return a == b and type(a) is type(b)
    return math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-12)


def assert_traces_match(c_lines: list[str], py_lines: list[str]) -> None:
    assert len(c_lines) == len(py_lines)
    for c_line, py_line in zip(c_lines, py_lines):
        got, want = json.loads(c_line), json.loads(py_line)
        assert list(got) == list(want)
        for key in ("tick", "rounds", "executable", "selected", "running"):
            assert got.get(key) == want.get(key), (key, c_line, py_line)
        assert close(got["theta"], want["theta"])
        for field in ("activation", "outputs", "thresholds"):
            if field not in want:
                continue
            assert list(got[field]) == list(want[field])
            for name in want[field]:
                assert close(got[field][name], want[field][name]), (field, name, c_line, py_line)


def python_lines(network: ir.Network, records: list[dict], rule: str | None = None,
                 engine: str | None = None) -> list[str]:
    return [format_record(r) for r in run_trace(network, records, rule, engine)]


def c_lines(network: ir.Network, records: list[dict], rule: str | None = None, flags=(),
            engine: str | None = None) -> list[str]:
    return c_backend.run_lines(network, [json.dumps(r) for r in records], rule, flags, engine)


# --- examples -------------------------------------------------------------------------------


EXAMPLE_RULES = [(path, rule) for path in EXAMPLES for rule in rules.same_kind(bndsl.load(path).params.rule)]
"""Each example under every rule that can run it (ebn programs under ebn alone)."""


@pytest.mark.parametrize("path, rule", EXAMPLE_RULES, ids=[f"{p.stem}-{r}" for p, r in EXAMPLE_RULES])
def test_examples_match_the_interpreter(path: Path, rule: str):
    network = bndsl.load(path)
    records = random_records(network, seed=len(path.stem), ticks=60)
    c, py = c_lines(network, records, rule), python_lines(network, records, rule)
    assert_traces_match(c, py)


def test_sanitizers_find_nothing():
    """Khepera (mkc) and the two-handed robot (maes89) under ASan + UBSan, with extreme inputs."""
    flags = ("-fsanitize=address,undefined", "-fno-sanitize-recover=all", "-g")
    khepera = bndsl.load(ROOT / "examples" / "khepera.bn")
    records = random_records(khepera, 3, 30)
    records[5]["ir"] = [math.nan] * 8
    records[6]["light"] = [math.inf, -math.inf, 1e308, -1e308, 5e-324, 0.0, -0.0, math.nan]
    records[7]["battery"] = math.nan
    assert_traces_match(c_lines(khepera, records, None, flags), python_lines(khepera, records))
    robot = bndsl.load(ROOT / "examples" / "two_handed_robot.bn")
    records = random_records(robot, 4, 30)
    assert_traces_match(c_lines(robot, records, "maes89", flags), python_lines(robot, records, "maes89"))


# --- random networks (hypothesis) -------------------------------------------------------------


@settings(max_examples=8, deadline=None, phases=[Phase.explicit, Phase.reuse, Phase.generate],
          suppress_health_check=list(HealthCheck))
@given(st.data())
def test_random_networks_give_the_same_bytes_on_every_engine(data):
    """Every engine variant (`runtime.backends.ENGINES`: numpy, compiled; the general C
    loop and, for mkc, the written-out one) forced by name, in both dialects: the same
    trace to the byte."""
    from strategies import input_records, networks

    network = data.draw(networks())
    records = data.draw(input_records(network))
    for rule in rules.same_kind(network.params.rule):
        reference = python_lines(network, records, rule, "compiled")
        assert python_lines(network, records, rule, "numpy") == reference, rule
        for engine in ("general", "unrolled") if rules.get(rule).written_out else ("general",):
            assert c_lines(network, records, rule, engine=engine) == reference, (rule, engine)


# --- names and numbers --------------------------------------------------------------------------


def weird_network() -> ir.Network:
    """Source names that are C keywords, libc macros, reserved or clash after upper-casing."""
    names = ["int", "NAN", "stdin", "main", "_Bool", "x y", "Z", "z", "errno", "a\"b\\c??/"]
    inputs = tuple(ir.Input(n, R) for n in names[:5]) + (ir.Input("EOF", ir.ValueType(ir.BOOL, 2)),)
    outputs = (ir.Output("double", R, -0.0), ir.Output("INFINITY", B, True))
    sensors = (ir.Sensor("z", ir.Binary(">", ir.InputRef(0, R), ir.InputRef(1, R), B)),
               ir.Sensor("Z", ir.InputElem(5, 1, B)), ir.Sensor("return", None))
    goals = (ir.Goal("goal", ir.Binary("/", ir.InputRef(2, R), ir.InputRef(3, R), R), None),
             ir.Goal("GOAL", None, 2))
    behaviors = tuple(
        ir.Behavior(name, (k % 3,), ((k + 1) % 3,), ((k + 2) % 3,), (0,) if k % 2 else (), (1,) if k == 2 else (),
                    (ir.Assign(0, ir.InputRef(k % 5, R)), ir.Assign(1, ir.SensorRef(k % 3))))
        for k, name in enumerate(["if", "If", "IF", "b-1", "a\"b\\c??/"]))
    return ir.Network("static", "dir/we*/rd.bn", ir.Params(theta=5.0), None, inputs, outputs, sensors, goals,
                      behaviors, (0, 0, 1), (0, 1))


def test_source_names_cannot_break_the_c():
    network = weird_network()
    generated = codegen.generate(network, main=True)
    header = generated.files["static.h"]
    assert "STATIC_B_IF = 0," in header and "STATIC_B_IF_2 = 1," in header and "STATIC_B_IF_3 = 2," in header
    rng = random.Random(5)
    records = [{**{n: rng.uniform(-2, 2) for n in ["int", "NAN", "stdin", "main", "_Bool"]},
                "EOF": [rng.random() < 0.5, rng.random() < 0.5]} for _ in range(20)]
    records[3]["return"] = 2
    py = python_lines(network, records)
    c = c_lines(network, records)
    assert_traces_match(c, py)
    assert json.loads(c[0])["activation"].keys() == {b.name for b in network.behaviors}


def echo_network() -> ir.Network:
    """Selected every tick (a constant goal), copying input `x` to output `y`."""
    behavior = ir.Behavior("copy", (), (), (), (0,), (), (ir.Assign(0, ir.InputRef(0, R)),))
    return ir.Network("echo", "<echo>", ir.Params(), None, (ir.Input("x", R),), (ir.Output("y", R, 0.0),), (),
                      (ir.Goal("always", ir.Const(1.0, R), None),), (behavior,), (), ())


@settings(max_examples=5, deadline=None, suppress_health_check=list(HealthCheck))
@given(st.lists(st.floats(allow_nan=True, allow_infinity=True), min_size=1, max_size=300))
def test_numbers_print_as_python_repr(values):
    records = [{"x": v} for v in values + [0.0, -0.0, 1e16, 1e15, 1e-4, 1e-5, 5e-324, 1.7976931348623157e308,
                                             0.1, 123456789012345678.0, math.inf, -math.inf, math.nan]]
    lines = c_lines(echo_network(), records)
    assert lines == python_lines(echo_network(), records)


def test_constants_round_trip_exactly():
    values = [0.1, 1 / 3, 5e-324, 1.7976931348623157e308, -2.5e-310, 1e23, math.pi]
    behavior = ir.Behavior("copy", (), (), (), (0,), (), ())
    outputs = tuple(ir.Output(f"o{i}", R, v) for i, v in enumerate(values))
    network = ir.Network("constants", "<c>", ir.Params(), None, (), outputs, (), (ir.Goal("g", ir.Const(1.0, R), None),),
                         (behavior,), (), ())
    (line,) = c_lines(network, [{}])
    assert [float(v) for v in json.loads(line)["outputs"].values()] == values


# --- the driver's input errors -----------------------------------------------------------------


@pytest.mark.parametrize("line, message", [
    ('{"battery": 1}', "missing input `ir`"),
    ('{"nope": 1}', "unknown input `nope`"),
    ('{"ir": [1, 2]}', "wrong number of values for input `ir`"),
    ('{"battery": true}', "must be a number"),
    ('{"in_area": 1}', "must be true or false"),
    ('{"ir": [1, ', "malformed JSON"),
    ('[1]', "malformed JSON"),
])
def test_the_driver_reports_bad_input_lines(line, message):
    khepera = bndsl.load(ROOT / "examples" / "khepera.bn")
    binary = c_backend.executable(khepera)
    good = json.dumps(random_records(khepera, 1, 1)[0])
    result = subprocess.run([str(binary)], input=good + "\n" + line + "\n", capture_output=True, text=True)
    assert result.returncode == 1
    assert result.stderr.startswith("<stdin>:2: ") and message in result.stderr, result.stderr
    assert len(result.stdout.splitlines()) == 1


# --- the shared library, the planner, the report ---------------------------------------------------


def test_report_sizes_are_the_compiled_sizeof():
    from bndsl.codegen.report import sizes

    network = bndsl.load(ROOT / "examples" / "two_handed_robot.bn")
    compiled = c_backend.CompiledNetwork(network, "maes89")
    found = sizes(compiled.generated.context)
    assert found["state"] == compiled.sizeof_state()
    assert found["inputs"] == compiled.sizeof_inputs()
    assert found["outputs"] == compiled.sizeof_outputs()
    assert found["planner"] == compiled.sizeof_planner()


def test_c_interpreter_ticks_like_the_interpreter():
    from bndsl.runtime.interpreter import Interpreter

    network = bndsl.load(ROOT / "examples" / "khepera.bn")
    py, c = Interpreter(network), Interpreter(network, backend="c")
    py_state, c_state = py.initial_state(), c.initial_state()
    for inputs in random_records(network, 9, 80):
        a, b = py.tick(py_state, inputs), c.tick(c_state, inputs)
        assert (a.selected, a.rounds, a.theta) == (b.selected, b.rounds, b.theta)
        assert np.allclose(a.activation, b.activation, rtol=1e-9, atol=0)
        assert a.outputs == b.outputs
        assert np.array_equal(py_state.activation, c_state.activation)


@pytest.mark.parametrize("score, rule", [(None, "mkc"), ("paper", "mkc"), (None, "maes89")])
@pytest.mark.parametrize("name", ["chain", "two_handed_robot", "blocks_world", "khepera_symbolic"])
def test_generated_planner_chooses_the_python_planners_path(name: str, score, rule):
    import dataclasses

    from planner_networks import symbolic_trees

    network = bndsl.load(ROOT / "examples" / f"{name}.bn")
    network = dataclasses.replace(network, plan=dataclasses.replace(network.plan, score=score, transpositions=False),
                                  params=dataclasses.replace(network.params, rule=rule))
    tree, path, nodes = symbolic_trees(network)
    assert path == tree.sequence and nodes == tree.nodes
    assert nodes <= sum(network.plan.breadth ** d for d in range(network.plan.depth + 1))


# --- the command --------------------------------------------------------------------------------


def test_bnc_compile_writes_the_files_and_reports(tmp_path, capsys):
    from bndsl.cli.main import main
    from bndsl.codegen.report import sizes

    out = tmp_path / "out"
    assert main(["compile", str(ROOT / "examples" / "khepera.bn"), "-o", str(out), "--main", "--report"]) == 0
    report = capsys.readouterr().out
    found = sizes(codegen.generate(bndsl.load(ROOT / "examples" / "khepera.bn")).context)
    for name in ("state", "inputs", "outputs", "planner"):
        assert re.search(rf"khepera_{name}\s+{found[name]}\n", report), name
    assert re.search(r"khepera_enable_holder\s+5\n", report)
    assert sorted(p.name for p in out.iterdir()) == sorted(["khepera.c", "khepera.h", "main.c", *codegen.DRIVER_SUPPORT])
    header = (out / "khepera.h").read_text()
    assert header.startswith("/* generated by bnc from ") and "do not edit" in header.splitlines()[0]
    assert "#ifndef KHEPERA_H" in header and "khepera_planner" in header
    assert main(["compile", str(ROOT / "examples" / "khepera.bn"), "-o", str(tmp_path / "np"), "--no-plan"]) == 0
    assert "khepera_planner" not in (tmp_path / "np" / "khepera.h").read_text()
    assert main(["compile", str(ROOT / "examples" / "khepera.bn")]) == 2      # nothing to do: a usage error


@pytest.mark.parametrize("rule", ["mkc", "maes89"])
def test_a_large_random_network_matches_the_interpreter(rule: str):
    """60 behaviors over 120 propositions (the interpreter's numpy path, not its small kernel)."""
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from bench_interpreter import random_counts, random_network

    network = random_network(60, seed=4, rule=rule)
    records = random_counts(network, 40, seed=5)
    assert_traces_match(c_lines(network, records), python_lines(network, records))


@pytest.mark.parametrize("rule", ["mkc", "maes89"])
def test_the_general_loop_under_sanitizers(rule: str):
    """The list-walking code of large networks, including the pairs that share several
    sensors (this network has some), under ASan + UBSan."""
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from bench_interpreter import random_counts, random_network

    network = random_network(60, seed=4, rule=rule)
    assert codegen.generate(network).context.enable_multi
    records = random_counts(network, 20, seed=6)
    flags = ("-fsanitize=address,undefined", "-fno-sanitize-recover=all", "-g")
    assert_traces_match(c_lines(network, records, None, flags), python_lines(network, records))


def test_bnc_run_with_the_c_backend_gives_the_python_summary(capsys):
    from bndsl.cli.main import main

    summaries = []
    for backend in ("py", "c"):
        assert main(["run", str(ROOT / "examples" / "khepera.bn"), "--world", "khepera", "--backend", backend,
                     "--seed", "3", "--max-ticks", "400", "--json"]) == 0
        summaries.append(json.loads(capsys.readouterr().out.splitlines()[-1]))
    assert summaries[0] == summaries[1]
    assert summaries[0]["ticks"] == 400


def test_planning_on_the_c_backend_drives_the_world_model_with_compiled_do_blocks():
    """Under `--backend c --plan` the forward model's controllers are the compiled `do`
    blocks: every controller call goes through the library, and the tree is the Python one."""
    from bndsl.runtime.interpreter import Interpreter
    from bndsl.runtime.planner import Planner
    from bndsl.runtime.worlds.khepera_host import KheperaHost

    network = bndsl.load(ROOT / "examples" / "khepera.bn")
    trees, calls = [], []
    for backend in ("py", "c"):
        interpreter = Interpreter(network, backend=backend)
        if backend == "c":
            compiled_do = interpreter.backend._c_outputs_of

            def counted(*args, compiled_do=compiled_do):
                calls.append(args[2])
                return compiled_do(*args)
            interpreter.backend._c_outputs_of = counted
        host = KheperaHost(network, plan_step=4)
        host.reset(2)
        model = host.forward_model()
        assert model.trusted_inputs
        trees.append(Planner(interpreter, model, network.plan).build(interpreter.initial_state()))
    assert trees[0].sequence == trees[1].sequence and trees[0].nodes == trees[1].nodes
    assert len(calls) >= trees[1].nodes - 1 and set(calls) - {-1}


class PathModel:
    """A forward model that predicts inputs: Khepera's readings as a deterministic function of
    the behaviors run so far, so the program's `score = -min(light)` ranks the leaves."""

    predicts_inputs = True

    @staticmethod
    def inputs(path: tuple[int, ...]) -> dict:
        seed = 7
        for b in path:
            seed = (seed * 31 + b + 1) % 1009
        light = [451.0 + (seed * (i + 3)) % 49 for i in range(8)]   # light_low: follow_light can run
        ir_values = [float((seed * (i + 5)) % 1024) for i in range(8)]
        return {"ir": ir_values, "light": light, "battery": float(seed % 1000),
                "light_dist": float((seed * 7) % 790), "in_area": seed % 2 == 0}


def test_host_world_model_callbacks_rank_leaves_like_the_python_planner():
    import ctypes
    import dataclasses

    from bndsl.runtime.forward_model import ForwardModel, Observation
    from bndsl.runtime.interpreter import Interpreter
    from bndsl.runtime.planner import Planner

    network = bndsl.load(ROOT / "examples" / "khepera.bn")
    network = dataclasses.replace(network, plan=dataclasses.replace(network.plan, depth=5, transpositions=False))

    class Model(ForwardModel):
        predicts_inputs = True

        def initial(self):
            return ()

        def predict(self, state, behavior, controller):
            return state + (behavior,)

        def observe(self, state):
            return Observation(PathModel.inputs(state), tuple([0] * len(network.sensors)))

    interpreter = Interpreter(network)
    tree = Planner(interpreter, Model()).build(interpreter.initial_state())

    compiled = c_backend.CompiledNetwork(network)
    slots: list[tuple[int, ...]] = [()] * (network.plan.depth + 1)
    predict_type = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_int, ctypes.c_int, ctypes.c_int)
    observe_type = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_int, ctypes.c_void_p, ctypes.POINTER(ctypes.c_int))

    def predict(_context, source, target, behavior):
        slots[target] = slots[source] + (behavior,)

    def observe(_context, slot, inputs, _counts):
        values, _ = interpreter.convert_inputs(PathModel.inputs(slots[slot]))
        compiled.inputs_from_doubles(inputs, compiled.flat_inputs(values))

    class WorldModel(ctypes.Structure):
        _fields_ = [("context", ctypes.c_void_p), ("predicts_inputs", ctypes.c_int),
                    ("predict", predict_type), ("observe", observe_type)]

    model = WorldModel(None, 1, predict_type(predict), observe_type(observe))
    state, inputs, planner = compiled.buffer("state"), compiled.buffer("inputs"), compiled.buffer("planner")
    compiled.init(state)
    compiled.init_inputs(inputs)
    length = compiled.plan(planner, state, inputs, ctypes.addressof(model))
    assert tree.score_mode == "expression" and tree.nodes > 20
    first_children, node = [], tree.root
    while node.children:
        node = node.children[0]
        first_children.append(node.behavior)
    assert tree.sequence != tuple(first_children)      # the score, not the ranking, chose
    assert tuple(compiled.plan_step(planner, i) for i in range(length)) == tree.sequence
    assert compiled.plan_nodes(planner) == tree.nodes


def test_every_power_of_two_and_random_doubles_print_as_python_repr():
    """Next to a power of two the shortest round-trip digits need not be the nearest ones
    (2^-24 is 5.960464477539063e-08, not ...0625e-08); a subnormal has fewer digits of
    precision (5e-324, 1e-310): both without a search over lengths."""
    import struct

    rng = random.Random(11)
    values = [math.ldexp(1.0, e) for e in range(-1074, 1024)]
    values += [math.nextafter(v, math.inf) for v in values[::5]] + [math.nextafter(v, 0.0) for v in values[::5]]
    values += [k * 5e-324 for k in range(1, 2000)] + [float(f"{d}e-{e}") for d in (1, 7, 25, 123) for e in range(308, 324)]
    values += [struct.unpack("<d", struct.pack("<Q", rng.getrandbits(64)))[0] for _ in range(3000)]
    records = [{"x": v} for v in values]
    assert c_lines(echo_network(), records) == python_lines(echo_network(), records)


def test_the_driver_prints_edge_cases_as_python_repr():
    """The few-tries printer at its edges: subnormals (fewer digits than 15 survive), signed
    zero, the switch to exponents at 1e16 and 1e-5, sums that need 17 digits, integers,
    the largest and smallest exponents, and the digits next to powers of two."""
    values = [5e-324, -5e-324, 1e-323, 2.2250738585072014e-308, 2.225073858507201e-308, 1e-310, 0.0, -0.0,
              1e16, 9999999999999998.0, 1e15, 123456789012345.0, 1e-4, 1e-5, 0.1 + 0.2, 0.3, 1 / 3, 2 / 3,
              1.0, 2.0, 3.0, 42.0, -7.0, 2.0 ** 53, 2.0 ** 53 + 2, 1.7976931348623157e308, -1e308, 1e300,
              1e-300, 2.0 ** -24, 2.0 ** -1022, 2.0 ** 1023, 9007199254740993.0, 0.1, 100.0, 1e22, 1e23]
    records = [{"x": v} for v in values]
    assert c_lines(echo_network(), records) == python_lines(echo_network(), records)


PROGRAMS = EXAMPLES + [p for p in sorted((ROOT / "spec" / "conformance").glob("*/network.bn")) if has_c_engine(p)]


@pytest.mark.parametrize("path", PROGRAMS, ids=lambda p: p.parent.name if p.name == "network.bn" else p.stem)
def test_every_program_compiles_strictly_with_its_search_tree_and_driver(path: Path, tmp_path):
    """What `bnc compile FILE -o DIR --main` writes builds with the issue's flags."""
    generated = codegen.generate(bndsl.load(path), main=True)
    generated.write(tmp_path)
    sources = [str(tmp_path / name) for name in generated.files if name.endswith(".c")]
    result = subprocess.run([c_backend.compiler(), *c_backend.CC_FLAGS, *sources, "-lm", "-o", str(tmp_path / "a.out")],
                            capture_output=True, text=True)
    assert result.returncode == 0, result.stderr


PLAN_DRIVER = r"""
#include "@P@.h"
#include <stdio.h>
int main(void)
{
    static @P@_state state;
    static @P@_inputs inputs;
    static @P@_planner planner;
    int i, n;
    @P@_init(&state);
    @P@_init_inputs(&inputs);
    n = @P@_plan(&planner, &state, &inputs, 0);
    for (i = 0; i < n; ++i) {
        printf("%d ", @P@_plan_step(&planner, i));
    }
    printf("%ld\n", @P@_plan_nodes(&planner));
    return 0;
}
"""


@pytest.mark.parametrize("name", ["two_handed_robot", "blocks_world"])
def test_the_search_tree_under_sanitizers(name: str):
    import dataclasses

    network = bndsl.load(ROOT / "examples" / f"{name}.bn")
    network = dataclasses.replace(network, params=dataclasses.replace(network.params, rule="maes89"))
    generated = codegen.generate(network)
    text = PLAN_DRIVER.replace("@P@", generated.context.prefix)
    binary = c_backend.build(generated, "exe", ("-fsanitize=address,undefined", "-fno-sanitize-recover=all", "-g"),
                             extra_files={"plan.c": text})
    result = subprocess.run([str(binary)], capture_output=True, text=True)
    assert result.returncode == 0 and result.stderr == "", result.stderr
    *steps, nodes = result.stdout.split()
    assert int(nodes) > len(steps) > 0


def test_two_networks_live_in_one_program(tmp_path):
    """Every global is prefixed: two generated networks link into one program."""
    sources, prefixes = [], []
    for name in ("khepera", "two_handed_robot"):
        generated = codegen.generate(bndsl.load(ROOT / "examples" / f"{name}.bn"))
        generated.write(tmp_path)
        prefixes.append(generated.context.prefix)
        sources.append(str(tmp_path / f"{generated.context.prefix}.c"))
    k, r = prefixes
    assert (k, r) == ("khepera", "two__handed__robot")
    main = [f'#include "{k}.h"', f'#include "{r}.h"', "#include <stdio.h>", "int main(void)", "{",
            f"    static {k}_state k;", f"    static {k}_inputs ki;", f"    static {k}_outputs ko;",
            f"    static {r}_state r;", f"    static {r}_inputs ri;",
            f"    static {r}_outputs ro;", f"    {k}_init(&k);", f"    {k}_init_inputs(&ki);",
            f"    {r}_init(&r);", f"    {r}_init_inputs(&ri);",
            f'    printf("%d %d\\n", {k}_step(&k, &ki, &ko), {r}_step(&r, &ri, &ro));',
            "    return 0;", "}", ""]
    (tmp_path / "both.c").write_text("\n".join(main))
    binary = tmp_path / "both"
    subprocess.run([c_backend.compiler(), *c_backend.CC_FLAGS, *sources, str(tmp_path / "both.c"), "-lm", "-o",
                    str(binary)], check=True, capture_output=True)
    khepera_winner, robot_winner = map(int, subprocess.run([str(binary)], capture_output=True, text=True,
                                                             check=True).stdout.split())
    assert khepera_winner >= -1 and robot_winner >= 0


def extremes_network(size: int) -> ir.Network:
    """Outputs min(v) and max(v) of an input array of ``size`` every tick."""
    array = ir.ValueType(ir.REAL, size)
    actions = tuple(ir.Assign(k, ir.Call(func, (ir.InputRef(0, array),), R)) for k, func in enumerate(("min", "max")))
    behavior = ir.Behavior("reduce", (), (), (), (0,), (), actions)
    return ir.Network(f"extremes{size}", "<extremes>", ir.Params(), None, (ir.Input("v", array),),
                      (ir.Output("lo", R, 0.0), ir.Output("hi", R, 0.0)), (),
                      (ir.Goal("always", ir.Const(1.0, R), None),), (behavior,), (), ())


SPECIAL = [math.nan, math.inf, -math.inf, 0.0, -0.0, 1.0, -1.0, 2.5, 5e-324]


@pytest.mark.parametrize("size", [1, 2, 3, 5, 8, 16, 17])
def test_min_and_max_of_an_array_keep_the_loops_value_to_the_bit(size):
    """Arrays up to expressions.TREE_LIMIT reduce as a tree, longer ones by the loop; either
    way the value is the left-to-right loop's, nan skipped and the first of equal values
    (0.0 and -0.0) kept: the printed traces, signs of zero included, are the interpreter's."""
    rng = random.Random(size)
    records = [{"v": [rng.choice(SPECIAL) for _ in range(size)]} for _ in range(60)]
    records += [{"v": [-0.0] + [0.0] * (size - 1)}, {"v": [math.nan] * size}, {"v": [0.0] * (size - 1) + [-0.0]}]
    network = extremes_network(size)
    assert c_lines(network, records) == python_lines(network, records)


@settings(max_examples=10, deadline=None, phases=[Phase.explicit, Phase.reuse, Phase.generate],
          suppress_health_check=list(HealthCheck))
@given(st.data(), st.sampled_from([(0.0, 50.0), (20.0, 0.0), (0.0, 0.0)]))
def test_zero_gains_match_the_interpreter(data, gains):
    """phi = 0 or delta = 0 (both allowed) make maes89's forward or conflictor weights 0, so
    a link whose sensor counts can still stay off the lists (the generated code's path for
    weights that are not all positive)."""
    import dataclasses

    from strategies import input_records, networks

    network = data.draw(networks(rule="maes89"))
    phi, delta = gains
    network = dataclasses.replace(network, params=dataclasses.replace(network.params, phi=phi, delta=delta))
    records = data.draw(input_records(network))
    assert_traces_match(c_lines(network, records), python_lines(network, records))


@settings(max_examples=8, deadline=None, phases=[Phase.explicit, Phase.reuse, Phase.generate],
          suppress_health_check=list(HealthCheck))
@given(st.data())
def test_c_backend_calls_in_any_order_match_the_interpreter(data):
    """`CBackend` reuses the compiled state's perception for the outputs of the tick it
    just spread; evaluations, controller outputs and forced commits in between must not
    leak into what it reports."""
    from bndsl.runtime.interpreter import Interpreter
    from strategies import input_records, networks

    def same(a, b) -> bool:
        return close(a, b) or (isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b))

    network = data.draw(networks())
    records = data.draw(input_records(network, min_size=2))
    py, c = Interpreter(network), Interpreter(network, backend="c")
    py_state, c_state = py.initial_state(), c.initial_state()
    for k, inputs in enumerate(records):
        other = records[(k + 1) % len(records)]
        a, b = py.spread(py_state, inputs), c.spread(c_state, inputs)
        if data.draw(st.booleans()):   # a controller query for other inputs in between
            values, overrides = py.convert_inputs(other)
            counts = py_state.counts.copy()
            for index, count in overrides.items():
                counts[index] = count
            truths, goals = py.evaluate(values, counts)
            c_truths, c_goals = c.evaluate(values, counts)
            assert truths.tolist() == c_truths.tolist() and np.allclose(goals, c_goals, rtol=1e-9, atol=1e-12)
            want, got = py.outputs(b.winner, other), c.outputs(b.winner, other)
            assert want.keys() == got.keys() and all(same(want[n], got[n]) for n in want)
        forced = data.draw(st.sampled_from([a.winner] + [i for i, e in enumerate(a.executable) if e]))
        ta, tb = py.commit(py_state, a, forced), c.commit(c_state, b, forced)
        assert (ta.selected, ta.rounds) == (tb.selected, tb.rounds)
        assert ta.truths.tolist() == tb.truths.tolist()
        assert ta.outputs.keys() == tb.outputs.keys()
        assert all(same(ta.outputs[n], tb.outputs[n]) for n in ta.outputs)
        assert np.allclose(py_state.activation, c_state.activation, rtol=1e-9, atol=1e-12)


def test_a_driver_built_before_is_found_without_generating_its_c(monkeypatch):
    """`bnc step --backend c` finds its cached driver by the network's IR and the
    generator's files, without generating the C again; another network is generated."""
    import dataclasses

    network = echo_network()
    built = c_backend.executable(network)

    def generate(*args, **kwargs):
        raise AssertionError("generated again")
    monkeypatch.setattr(codegen, "generate", generate)
    assert c_backend.executable(network) == built
    with pytest.raises(AssertionError, match="generated again"):
        c_backend.executable(dataclasses.replace(network, name="echo_other"))


def test_a_reduction_several_sensors_read_is_computed_once():
    """Khepera's sensors read max(ir) twice: the emitter shares it as one local, chosen from
    the IR (not by rewriting emitted text); the `do` blocks still call the helper."""
    generated = codegen.generate(bndsl.load(ROOT / "examples" / "khepera.bn"))
    (shared,) = generated.context.shared_reductions
    assert (shared.ctype, shared.local, shared.call) == ("double", "reduced0", "khepera_max_array8(in->ir)")
    text = generated.files["khepera.c"]
    assert text.count(shared.call) == 1 and text.count(shared.local) == 3
    assert all(shared.call not in c.code for c in generated.context.sensor_code + generated.context.goal_code)
