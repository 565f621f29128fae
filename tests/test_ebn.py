"""Rule `ebn` (Dorer's extended behavior networks): golden values from outside and the
engine's own laws (spec/semantics.md section 14).

The golden networks are rebuilt from the unit tests of the reference implementation
(magmaOffenburg's `kdo.ebn`, `ExtendedBehaviorNetworkTest` over `EBNTestBase`) and of
RHBP's activators.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from bndsl import check_source
from bndsl.cli.main import main
from bndsl.runtime.ebn import EbnEngine, goal_activations_plain
from bndsl.runtime.ebn_absmax import active_links, goal_activations
from bndsl.runtime.interpreter import Interpreter

DORER = """
network dorer_test
params {{ rule = ebn  order = {order}  theta = {theta}  transfer = {transfer} }}
resource resource1 = 1
sensor true1  : truth = 1
sensor false1 : truth = 0
goal true1 importance 0.8
goal not true1 importance 0.3
behavior competence1 {{
    pre true1, not false1
    add true1, false1
}}
behavior competence2 {{
    pre true1, not false1
    add true1, false1
    uses resource1
}}
"""
"""`EBNTestBase`'s network: perceptions true1 (τ = 1) and false1 (τ = 0); goal `true1`
(importance 0.8) and goal `not true1` (importance 0.3); two competences that need true1 and
`not false1` and have the effects true1 and false1 -- the effect true1 achieves the first
goal (a goal link) and undoes the second (a protected-goal link), the effect false1 undoes
the other competence's precondition `not false1` (a conflictor link); competence2 uses one
unit of resource1.  Dorer's test base turns the transfer function on (σ = the logistic
with gain 5 and sigma 0.55)."""


def network(text: str):
    net, diagnostics = check_source(text)
    assert net is not None, [d.message for d in diagnostics]
    return net


def dorer_text(order: str = "synchronous", theta: float = 0.8, transfer: bool = True) -> str:
    return DORER.format(order=order, theta=theta, transfer=str(transfer).lower())


def dorer(order: str = "synchronous", theta: float = 0.8, transfer: bool = True):
    return network(dorer_text(order, theta, transfer))


@pytest.mark.parametrize("order", ["synchronous", "sequential"])
def test_dorer_spread_activation_gives_043(order: str) -> None:
    """testSpreadActivation: after one spread both competences are executable (1.0) with
    activation 0.43 = 0.8 · 0.8 (goal link) − 0.7 · 0.3 (protected-goal link)."""
    interpreter = Interpreter(dorer(order))
    assert isinstance(interpreter.ebn, EbnEngine)
    spread = interpreter.spread(interpreter.initial_state(), {})
    assert spread.executability.tolist() == [1.0, 1.0]
    assert spread.activation == pytest.approx([0.43, 0.43], abs=1e-12)
    assert spread.goal_activation.tolist() == [[0.6400000000000001, -0.21], [0.6400000000000001, -0.21]]


def test_dorer_decide_runs_the_competence_without_a_resource() -> None:
    """testDecide: resource1's threshold is θ = 0.8 > 0.43, so only competence1 runs."""
    interpreter = Interpreter(dorer())
    result = interpreter.tick(interpreter.initial_state(), {})
    assert result.running == (0,) and result.selected == 0
    assert result.thresholds.tolist() == [0.8]


def test_dorer_decide_concurrent_runs_both() -> None:
    """testDecideConcurrent: with resource1's threshold at 0.2 both competences run."""
    interpreter = Interpreter(dorer(theta=0.2))
    result = interpreter.tick(interpreter.initial_state(), {})
    assert result.running == (0, 1)


def test_unserved_resource_threshold_falls_then_resets_when_used() -> None:
    interpreter = Interpreter(dorer())
    state = interpreter.initial_state()
    thresholds, running = [], []
    for _ in range(6):
        result = interpreter.tick(state, {})
        thresholds.append(round(float(result.thresholds[0]), 12))
        running.append(result.running)
    # a = 0.5 a + 0.43: 0.43, 0.645, 0.7525, 0.80625 ... while resource1's threshold falls
    # by 0.1 per tick it is requested unserved; granted at 0.6, it returns to θ = 0.8
    assert thresholds == [0.8, 0.7, 0.6, 0.8, 0.8, 0.8]
    assert running == [(0,), (0,), (0, 1), (0, 1), (0, 1), (0, 1)]


def test_orders_differ_after_the_first_round() -> None:
    """In one round, synchronous reads the previous round; sequential (Dorer's code) reads the already
    updated per-goal activations of earlier behaviors: different second rounds."""
    text = """
network chain
params { rule = ebn  order = ORDER  max_rounds = 1 }
resource body = 1
sensor has_key : truth = 0.2
goal open = 1
behavior open_door { pre has_key  add open  uses body }
behavior get_key { add has_key  uses body }
"""
    values = {}
    for order in ("synchronous", "sequential"):
        interpreter = Interpreter(network(text.replace("ORDER", order)))
        spread = interpreter.spread(interpreter.initial_state(), {})
        values[order] = spread.activation.tolist()
    assert values["synchronous"][0] == values["sequential"][0]
    # get_key is declared after open_door: in sequential order it already reads open_door's
    # new per-goal activation (γ · (1 − 0.2) · 0.8 = 0.512)
    assert values["synchronous"][1] == 0.0
    assert values["sequential"][1] == pytest.approx(0.8 * 0.8 * 0.8)


@pytest.mark.parametrize("x, expected", [(5.0, 0.5), (1.0, 0.1), (0.0, 0.0), (10.0, 1.0), (-3.0, 0.0), (12.0, 1.0)])
def test_rhbp_linear_activator(x: float, expected: float) -> None:
    """RHBP's LinearActivator from 0 (zero activation) to 10 (full): 5 gives 0.5, 1 gives
    0.1; outside the ramp it stays at 0 and 1."""
    net = network(f"""
network ramps
params {{ rule = ebn }}
input x : real
sensor lit : truth = ramp(x, 0, 10)
const folded = ramp({x}, 0, 10)
goal g = 1
behavior b {{ pre lit  add g }}
""")
    interpreter = Interpreter(net)
    truths, _ = interpreter.evaluate((x,), interpreter.initial_state().counts)
    assert truths.tolist() == [expected]
    from bndsl.checker import check_program
    from bndsl.parser import parse
    assert expected == Interpreter(net).evaluate((x,), np.zeros(1, dtype=np.int64))[0][0]
    program, _ = parse(f"network c\nconst folded = ramp({x}, 0, 10)\nbehavior b {{ }}\n")
    assert check_program(program)[0] is not None


def test_ramp_downwards_and_threshold() -> None:
    net = network("""
network ramps
params { rule = ebn }
input d : real
sensor near : truth = ramp(d, 100, 20)
sensor close : truth = threshold(d, 30)
goal g = 1
behavior b { pre near, close  add g }
""")
    interpreter = Interpreter(net)
    counts = interpreter.initial_state().counts
    assert interpreter.evaluate((60.0,), counts)[0].tolist() == [0.5, 1.0]
    assert interpreter.evaluate((10.0,), counts)[0].tolist() == [1.0, 0.0]
    assert interpreter.evaluate((float("nan"),), counts)[0].tolist() == [0.0, 0.0]


def test_effect_probability_and_degree_scale_the_goal_link() -> None:
    net = network("""
network graded
params { rule = ebn }
input light : real
sensor bright : truth = light
goal lit = 1 importance 0.5 relevance bright
behavior approach { add lit prob 0.5 degree bright }
""")
    interpreter = Interpreter(net)
    spread = interpreter.spread(interpreter.initial_state(), {"light": 0.25})
    # γ · (ι · r) · (p · τ(degree)) = 0.8 · (0.5 · 0.25) · (0.5 · 0.25)
    assert spread.goal_activation[0, 0] == pytest.approx(0.8 * 0.125 * 0.125)


def test_vectorized_spread_agrees_with_the_plain_one() -> None:
    rng = np.random.default_rng(7)
    lines = ["network random", "params { rule = ebn }", "resource r = 2"]
    S, G, B = 6, 3, 12
    lines += [f"input x{i} : real" for i in range(S)]
    lines += [f"sensor s{i} : truth = x{i}" for i in range(S)]
    lines += [f"goal g{j} = 1 importance {rng.uniform(0.1, 1):.3f}" for j in range(G)]
    for k in range(B):
        pre = sorted(set(rng.choice(S, 2).tolist()))
        add = sorted(set(rng.choice(S, 2).tolist()) - set(pre))
        rest = [s for s in range(S) if s not in add]
        dele = sorted(set(rng.choice(rest, 1).tolist()))
        goal = int(rng.integers(G))
        adds = ", ".join([f"s{s} prob 0.{k + 1}" for s in add] + [f"g{goal}"])
        lines.append(f"behavior b{k} {{ pre {', '.join(f's{s}' for s in pre)}  add {adds}  "
                     f"del {', '.join(f's{s}' for s in dele)}  uses r }}")
    interpreter = Interpreter(network("\n".join(lines)))
    state = interpreter.initial_state()
    links = interpreter.ebn.links
    for _ in range(20):
        inputs = {f"x{i}": float(rng.choice([0.0, 1.0, rng.uniform()])) for i in range(S)}    # idle entries too
        values, _ = interpreter.convert_inputs(inputs)
        truths, _ = interpreter.evaluate(values, state.counts)
        terms = links.goal_terms(truths, interpreter.ebn.strengths(values, truths))
        factor, ex = links.link_factors(truths)
        plain = goal_activations_plain(links, terms, state.goal_activation, factor, ex)
        for keep_idle in (True, False):         # the network's own layout, and the carrying entries'
            active = active_links(links, factor, ex, keep_idle)
            fast = goal_activations(links, terms, state.goal_activation, factor, ex, active)
            assert fast.tobytes() == plain.tobytes()
        interpreter.tick(state, inputs)


def test_ebn_trace_has_running_and_thresholds(tmp_path, capsys) -> None:
    program = tmp_path / "dorer.bn"
    program.write_text(dorer_text(theta=0.2))
    inputs = tmp_path / "in.jsonl"
    inputs.write_text("{}\n{}\n")
    assert main(["step", str(program), "--inputs", str(inputs)]) == 0
    lines = capsys.readouterr().out.splitlines()
    tick = json.loads(lines[1])
    assert list(tick)[-3:] == ["outputs", "running", "thresholds"]
    assert tick["running"] == ["competence1", "competence2"] and tick["selected"] == "competence1"
    import jsonschema
    schema = json.loads((__import__("pathlib").Path(__file__).parent.parent / "spec" / "trace.schema.json").read_text())
    jsonschema.Draft202012Validator({**schema, "$ref": "#/$defs/tick"}).validate(tick)


def test_another_rule_on_an_ebn_network_is_a_usage_error(tmp_path, capsys) -> None:
    program = tmp_path / "dorer.bn"
    program.write_text(dorer_text(theta=0.8))
    inputs = tmp_path / "in.jsonl"
    inputs.write_text("{}\n")
    assert main(["step", str(program), "--inputs", str(inputs), "--rule", "mkc"]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and "ebn" in err


@pytest.mark.parametrize("engine", ["unrolled"])
def test_an_engine_variant_without_an_ebn_form_is_a_usage_error(tmp_path, capsys, engine: str) -> None:
    program = tmp_path / "dorer.bn"
    program.write_text(dorer_text(theta=0.8))
    inputs = tmp_path / "in.jsonl"
    inputs.write_text("{}\n")
    backend = "py" if engine == "compiled" else "c"
    assert main(["step", str(program), "--inputs", str(inputs), "--backend", backend, "--engine", engine]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and "ebn" in err


def test_the_planner_ranks_ebn_children_by_executability_times_activation() -> None:
    """spec/planner.md section 1, rule ebn: the first child is the behavior the round grants
    first, the others follow by e · a; a planned symbolic run goes through."""
    from pathlib import Path

    import bndsl
    from bndsl import ir
    from bndsl.runtime.planner import Planner
    from bndsl.runtime.worlds.symbolic import SymbolicModel

    net = bndsl.load(Path(__file__).parent.parent / "spec" / "conformance" / "ebn_exclusive" / "network.bn")
    interpreter = Interpreter(net)
    planner = Planner(interpreter, SymbolicModel(interpreter, net.init), ir.Plan(breadth=3, depth=3))
    state = interpreter.initial_state()
    tree = planner.build(state)
    spread = interpreter.spread(state, {}, list(net.init))
    children = [child.behavior for child in tree.root.children]
    values = (spread.executability * spread.activation).tolist()
    assert children == sorted(np.flatnonzero(spread.executable).tolist(), key=lambda k: (-values[k], k))
    assert children[0] == spread.running[0]
    assert main(["run", str(Path(__file__).parent.parent / "spec" / "conformance" / "ebn_exclusive" / "network.bn"),
                 "--world", "symbolic", "--plan", "--max-ticks", "6", "--json"]) == 0


def test_opposite_contributions_of_equal_magnitude_go_to_the_first() -> None:
    """γ = δ and τ = 0.5: `b`'s successor entry (it adds `p`, which `a` needs) and its
    conflictor entry (it deletes `q`, which `a` needs) carry +x and −x; the successor comes
    first in tie order and wins, in the vectorized spread as in the plain one."""
    net = network("""
network opposite
params { rule = ebn  gamma = 0.7  delta = 0.7 }
sensor p : truth = 0.5
sensor q : truth = 0.5
goal g = 1
behavior a { pre p, q  add g }
behavior b { add p  del q }
""")
    interpreter = Interpreter(net, engine="numpy")
    engine = interpreter.ebn
    state = interpreter.initial_state()
    interpreter.tick(state, {})
    truths = np.array([0.5, 0.5])
    terms = engine.links.goal_terms(truths, np.ones(1))
    factor, ex = engine.links.link_factors(truths)
    fast = goal_activations(engine.links, terms, state.goal_activation, factor, ex)
    plain = goal_activations_plain(engine.links, terms, state.goal_activation, factor, ex)
    assert fast.tobytes() == plain.tobytes()
    assert fast[1, 0] > 0.0 and fast[1, 0] == 0.7 * 0.5 * state.goal_activation[0, 0]


@pytest.mark.parametrize("engine", ["numpy", "compiled"])
def test_a_behavior_tried_after_the_units_ran_out_still_requests_its_resource(engine: str) -> None:
    """`a` (activation 0.8 = θ) takes wheels' one unit; `b` then fails on wheels, but `c`
    is still tried and requests the camera below its threshold, which falls to 0.7.  The
    25 weak camera users make the network large enough for the grant to look for the
    point where nothing later can run (it must not stop before `c`)."""
    weak = "\n".join(f"behavior d{i} {{ add g prob 0.05  uses camera }}" for i in range(25))
    net = network(f"""
network grant_order
params {{ rule = ebn }}
resource wheels = 1
resource camera = 1
goal g = 1
behavior a {{ add g  uses wheels }}
behavior b {{ add g prob 0.6  uses wheels }}
behavior c {{ add g prob 0.3  uses camera }}
{weak}
""")
    from oracle_ebn import EbnOracle

    interpreter, oracle = Interpreter(net, engine=engine), EbnOracle(net)
    state, reference = interpreter.initial_state(), oracle.initial_state()
    results = []
    for _ in range(3):
        got, want = interpreter.tick(state, {}), oracle.tick(reference, {})
        assert (list(got.running), got.thresholds.tolist()) == (want.running, want.thresholds)
        results.append(got)
    assert results[0].running == (0,)
    assert results[1].thresholds.tolist() == [0.8, 0.8 - 0.1]
