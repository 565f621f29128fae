"""Self-describing traces: the header, the world's state, tree records, the inspector's
terms, the schema of every record, and old header-less traces still loading."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import jsonschema
import numpy as np
import pytest

from bndsl.cli.main import main
from bndsl.runtime.trace_read import TraceError, load, read_trace

ROOT = Path(__file__).resolve().parent.parent
KHEPERA = str(ROOT / "examples" / "khepera.bn")
ROBOT = str(ROOT / "examples" / "two_handed_robot.bn")
VALIDATOR = jsonschema.Draft202012Validator(json.loads((ROOT / "spec" / "trace.schema.json").read_text()))


def records(path: Path) -> list[dict]:
    return [json.loads(line) for line in path.read_text().splitlines()]


def test_schema_is_a_valid_2020_12_schema():
    jsonschema.Draft202012Validator.check_schema(VALIDATOR.schema)


def test_symbolic_planned_trace_has_header_trees_and_counts(tmp_path, capsys):
    path = tmp_path / "t.jsonl"
    assert main(["run", ROBOT, "--world", "symbolic", "--plan", "--trace", str(path), "--terms"]) == 0
    lines = records(path)
    for record in lines:
        VALIDATOR.validate(record)
    header = lines[0]
    assert header["record"] == "header" and header["command"] == "run"
    assert header["scene"]["kind"] == "symbolic" and "hand_is_empty" in header["scene"]["propositions"]
    assert header["run"]["plan"] is True and header["run"]["world"] == "symbolic"
    trees = [r for r in lines if r.get("record") == "tree"]
    ticks = [r for r in lines if "record" not in r]
    assert trees and ticks
    assert [t["decision"] for t in trees] == list(range(len(trees)))
    assert all(t["decision"] is not None for t in ticks)
    # each tree comes before the tick it planned, and that tick runs the plan's first step
    for tree in trees:
        position = lines.index(tree)
        planned = lines[position + 1]
        assert planned["tick"] == tree["tick"] and planned["selected"] == tree["sequence"][0]
    first = ticks[0]
    assert first["world"]["counts"]["hand_is_empty"] == 2
    assert set(first["true"]) >= {"hand_is_empty", "operational"}


def test_header_holds_bnc_graph_json_and_its_sha256(tmp_path, capsys):
    path = tmp_path / "t.jsonl"
    assert main(["run", ROBOT, "--world", "symbolic", "--trace", str(path)]) == 0
    capsys.readouterr()
    assert main(["graph", ROBOT, "--format", "json"]) == 0
    printed = capsys.readouterr().out
    header = records(path)[0]
    assert header["network"] == json.loads(printed)
    assert header["network_sha256"] == hashlib.sha256(printed.encode()).hexdigest()


def test_khepera_trace_has_scene_pose_and_terms_that_replay_the_tick(tmp_path, capsys):
    path = tmp_path / "k.jsonl"
    assert main(["run", KHEPERA, "--world", "khepera", "--plan", "--seed", "3", "--max-ticks", "30",
                 "--trace", str(path), "--terms", "--json"]) == 0
    capsys.readouterr()
    lines = records(path)
    for record in lines:
        VALIDATOR.validate(record)
    scene = lines[0]["scene"]
    assert scene["kind"] == "khepera" and scene["near_light"] == 800.0 and len(scene["ir_sensors"]) == 8
    ticks = [r for r in lines if "record" not in r]
    assert len(ticks) == 30
    for record in ticks:
        terms = record["terms"]
        assert terms["final"] == list(record["activation"].values())    # the replay ends where the tick did
        assert len(terms["theta_rounds"]) == record["rounds"] and terms["theta_rounds"][-1] == record["theta"]
        for name, explained in terms["behaviors"].items():
            assert explained["after_rounds"][-1] == record["activation"][name]
        world = record["world"]
        assert 0 <= world["x"] <= 1000 and 0 <= world["y"] <= 1000 and len(world["ir"]) == 8
    # poses follow one another: the robot moves at most 5 mm a tick
    steps = [np.hypot(b["world"]["x"] - a["world"]["x"], b["world"]["y"] - a["world"]["y"])
             for a, b in zip(ticks, ticks[1:])]
    assert max(steps) <= 5.5


def test_float_runs_replay_their_terms_in_float(tmp_path, capsys):
    """--real float --terms: the replay runs in the run's precision, so it ends on the
    float tick's activations, and every number in the record is plain JSON."""
    path = tmp_path / "f.jsonl"
    assert main(["run", KHEPERA, "--world", "khepera", "--seed", "3", "--max-ticks", "20", "--real", "float",
                 "--trace", str(path), "--terms"]) == 0
    capsys.readouterr()
    ticks = [r for r in records(path) if "record" not in r]
    assert len(ticks) == 20
    for record in ticks:
        assert record["terms"]["final"] == list(record["activation"].values())


def test_terms_under_rule_ebn_is_a_usage_error(tmp_path, capsys):
    path = tmp_path / "e.jsonl"
    assert main(["run", str(ROOT / "examples" / "khepera_ebn.bn"), "--world", "khepera", "--max-ticks", "3",
                 "--trace", str(path), "--terms"]) == 2
    assert "rule `ebn` has none" in capsys.readouterr().err
    assert not path.exists()


def test_first_round_terms_sum_to_the_interpreters_terms():
    from bndsl.frontend import check_file
    from bndsl.runtime.interpreter import Interpreter
    from bndsl.runtime.trace_terms import tick_terms

    network, _, _ = check_file(str(ROOT / "spec" / "conformance" / "conflict" / "network.bn"))
    for rule in ("mkc", "maes89"):
        interpreter = Interpreter(network, rule)
        state = interpreter.initial_state()
        inputs = {"want_paint": 1.0, "want_polish": 0.2}
        for _ in range(3):
            d1, d2, d3 = interpreter.terms(state, inputs)
            result = interpreter.tick(state.copy(), inputs)
            terms = tick_terms(interpreter, state, result.truths, result.goals, result.rounds, result.selected)
            for b, name in enumerate(interpreter.behavior_names):
                explained = terms["behaviors"][name]
                assert sum(explained["delta1"].values()) == pytest.approx(d1[b])
                assert sum(explained["delta2"].values()) == pytest.approx(d2[b])
                assert sum(d["first_round"] for d in explained["delta3"]) == pytest.approx(d3[b])
            assert terms["final"] == result.activation.tolist()
            interpreter.tick(state, inputs)


def test_step_writes_the_header_first_and_runs_are_byte_identical(tmp_path, capsys):
    inputs = tmp_path / "in.jsonl"
    inputs.write_text(json.dumps({"ir": [0] * 8, "light": [480.0] * 8, "battery": 300, "light_dist": 900,
                                  "in_area": False}) + "\n")
    assert main(["step", KHEPERA, "--inputs", str(inputs)]) == 0
    first = capsys.readouterr().out
    assert main(["step", KHEPERA, "--inputs", str(inputs)]) == 0
    assert capsys.readouterr().out == first
    header, tick = (json.loads(line) for line in first.splitlines())
    VALIDATOR.validate(header)
    assert header["command"] == "step" and header["scene"] is None and tick["tick"] == 1


def test_an_old_header_less_trace_loads_with_a_synthesized_header(tmp_path):
    golden = ROOT / "spec" / "conformance" / "khepera" / "expected.jsonl"
    trace = read_trace(golden)
    assert trace.header["synthesized"] is True
    assert [b["name"] for b in trace.header["network"]["behaviors"]] == list(trace.ticks()[0]["activation"])
    assert len(trace.ticks()) == len(golden.read_text().splitlines())


@pytest.mark.parametrize("text, message", [
    ("{oops\n", "t.jsonl:1: malformed JSON"),
    ("[1]\n", "t.jsonl:1: expected a JSON object"),
    ('{"tick": 1}\n', "t.jsonl:1: not a trace record"),
    ('{"record": "mystery"}\n', "unknown record kind `mystery`"),
])
def test_unreadable_traces_name_file_and_line(tmp_path, text, message):
    (tmp_path / "t.jsonl").write_text(text)
    with pytest.raises(TraceError, match=message):
        load(tmp_path / "t.jsonl")


def test_a_run_directory_yields_its_traces(tmp_path):
    golden = ROOT / "spec" / "conformance" / "khepera" / "expected.jsonl"
    (tmp_path / "traces").mkdir()
    (tmp_path / "traces" / "b.jsonl").write_text(golden.read_text())
    (tmp_path / "a.jsonl").write_text(golden.read_text())
    assert [t.name for t in load(tmp_path)] == ["a.jsonl", "b.jsonl"]
    (tmp_path / "empty").mkdir()
    with pytest.raises(TraceError, match="holds no trace"):
        load(tmp_path / "empty")


def test_experiment_writes_the_first_trials_traces_as_bnc_run_does(tmp_path, capsys):
    """The trial's traces are `bnc run --trace`'s lines for the same seed, trees included:
    one writer behind both (the episode runner passes the run loop's tree hook on)."""
    from bndsl.runtime.execution import task_seed

    out = tmp_path / "out"
    options = ["--world", "khepera", "--max-ticks", "40", "-W", "plan_step=2"]
    assert main(["experiment", KHEPERA, *options, "--trials", "1", "--seed", "2", "--workers", "0",
                 "--out", str(out), "--no-plots"]) == 0
    traces = sorted((out / "traces").glob("*.jsonl"))
    assert [p.name for p in traces] == ["trial-0-network.jsonl", "trial-0-planning.jsonl"]
    for path, plan in zip(traces, ([], ["--plan"])):
        lines = records(path)
        for record in lines:
            VALIDATOR.validate(record)
        header = lines[0]
        assert header["command"] == "experiment" and header["scene"]["kind"] == "khepera"
        assert header["run"]["condition"] == ("planning" if plan else "network") and header["run"]["plan"] == bool(plan)
        run = tmp_path / f"run{len(plan)}.jsonl"
        assert main(["run", KHEPERA, *options, *plan, "--seed", str(task_seed(2, 0)), "--until", "recharge_battery",
                     "--trace", str(run)]) == 0
        assert path.read_text().splitlines()[1:] == run.read_text().splitlines()[1:]
    planned = records(traces[1])
    trees = [r for r in planned if r.get("record") == "tree"]
    assert trees and all("decision" in r and "winner" in r for r in planned[1:] if "record" not in r)
    assert {r["decision"] for r in planned[1:] if "record" not in r} == {t["decision"] for t in trees}
    assert "trace" not in json.loads((out / "results.json").read_text())["trials"][0]
    capsys.readouterr()
    assert main(["view", str(out), "-o", str(tmp_path / "page.html")]) == 0
    assert "2 traces" in capsys.readouterr().out
