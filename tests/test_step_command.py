"""`bnc step`: the trace contract (`spec/design.md` section 4), the schema, and one-line errors."""

from __future__ import annotations

import json
import math
from pathlib import Path

import jsonschema
import pytest

from bndsl.cli.main import main
from bndsl.runtime import Agent
from bndsl.runtime.trace import TRACE_KEYS, format_record

ROOT = Path(__file__).resolve().parent.parent
KHEPERA = ROOT / "spec" / "conformance" / "khepera" / "network.bn"
SCHEMA = json.loads((ROOT / "spec" / "trace.schema.json").read_text())
GOOD = {"ir": [0] * 8, "light": [480.0] * 8, "battery": 300, "light_dist": 900, "in_area": False}


def step(tmp_path, capsys, lines, *extra, program=KHEPERA):
    inputs = tmp_path / "in.jsonl"
    inputs.write_text("".join(line + "\n" for line in lines))
    status = main(["step", str(program), "--inputs", str(inputs), *extra])
    out, err = capsys.readouterr()
    return status, out, err


def validate(instance, definition: str = "") -> None:
    """``instance`` against the trace schema, or one of its definitions (``$defs``)."""
    schema = SCHEMA if not definition else {**SCHEMA, "$ref": f"#/$defs/{definition}"}
    jsonschema.Draft202012Validator(schema).validate(instance)


def test_trace_lines_follow_the_contract_and_the_schema(tmp_path, capsys):
    status, out, err = step(tmp_path, capsys, [json.dumps(GOOD)] * 3)
    assert status == 0 and err == ""
    header, *lines = out.splitlines()
    assert json.loads(header)["record"] == "header"
    validate(json.loads(header), "header")
    assert len(lines) == 3
    for number, line in enumerate(lines, start=1):
        record = json.loads(line)
        assert tuple(record) == TRACE_KEYS
        assert record["tick"] == number
        validate(record, "tick")


def test_every_golden_trace_satisfies_the_schema():
    for golden in (ROOT / "spec" / "conformance").glob("*/expected.jsonl"):
        for line in golden.read_text().splitlines():
            validate(json.loads(line))


def test_a_non_finite_output_breaks_the_schema_unless_it_is_a_string():
    tick = {"tick": 1, "theta": 1.0, "rounds": 1, "activation": {}, "executable": [], "selected": None}
    with pytest.raises(jsonschema.ValidationError):
        validate({**tick, "outputs": {"x": "inf"}}, "tick")
    with pytest.raises(ValueError):
        format_record({**tick, "outputs": {"x": math.inf}})     # JSON has no infinity
    validate({**tick, "outputs": {"x": "Infinity"}}, "tick")


def test_rule_option_changes_the_dialect(tmp_path, capsys):
    conflict = ROOT / "spec" / "conformance" / "conflict" / "network.bn"
    line = json.dumps({"want_paint": 1.0, "want_polish": 0.2})
    _, mkc, _ = step(tmp_path, capsys, [line], program=conflict)
    _, maes, _ = step(tmp_path, capsys, [line], "--rule", "maes89", program=conflict)
    assert json.loads(mkc.splitlines()[1])["activation"] != json.loads(maes.splitlines()[1])["activation"]


def test_pretty_view_shows_every_behavior_and_the_winner(tmp_path, capsys):
    status, out, _ = step(tmp_path, capsys, [json.dumps(GOOD)], "--pretty")
    assert status == 0
    assert "tick 1" in out and "▶" in out
    for name in ("recharge_battery", "follow_light", "avoid_obstacles", "go_straight"):
        assert name in out


def test_pretty_view_under_ebn_marks_the_whole_running_set(tmp_path, capsys):
    """Tick 12 of the drive-and-scan golden runs drive and look: both are marked, and the
    header names the set and the resource thresholds (look's `pan` is in the outputs)."""
    golden = ROOT / "spec" / "conformance" / "ebn_drive_scan"
    lines = (golden / "inputs.jsonl").read_text().splitlines()
    status, out, _ = step(tmp_path, capsys, lines, "--pretty", program=ROOT / "examples" / "drive_and_scan.bn")
    assert status == 0
    tick = out.split("tick 12 ")[1].splitlines()
    assert "running: drive + look  θ(wheels)=0.8  θ(camera)=0.7" in tick[0]
    assert sorted(line.split()[2] for line in tick[1:5] if line.lstrip().startswith("▶")) == ["drive", "look"]


@pytest.mark.parametrize("line, message", [
    ('{"ir": [1, 2]' + json.dumps(GOOD)[len('{"ir": [0, 0, 0, 0, 0, 0, 0, 0]'):],
     "in.jsonl:2: input `ir` needs 8 values, got 2"),
    (json.dumps({k: v for k, v in GOOD.items() if k != "battery"}), "in.jsonl:2: missing input `battery`"),
    (json.dumps({**GOOD, "battery": "full"}), "in.jsonl:2: input `battery` must be a number, got a string"),
    (json.dumps({**GOOD, "in_area": 1}), "in.jsonl:2: input `in_area` must be true or false, got 1"),
    (json.dumps({**GOOD, "ir": [0] * 7 + [True]}), "in.jsonl:2: element `ir[7]` must be a number, got true"),
    (json.dumps({**GOOD, "speed": 1}), "in.jsonl:2: unknown input `speed`"),
    ('{"ir": [1, 2,', "in.jsonl:2: malformed JSON: Expecting value (column 14)"),
    ("[1, 2]", "in.jsonl:2: expected a JSON object mapping input names to values"),
])
def test_bad_inputs_give_one_line_with_file_and_line(tmp_path, capsys, line, message):
    status, out, err = step(tmp_path, capsys, [json.dumps(GOOD), line])
    assert status == 1
    assert out == ""                      # no partial trace
    assert err.strip().endswith(message)
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_missing_inputs_file_and_unknown_backend(tmp_path, capsys):
    assert main(["step", str(KHEPERA), "--inputs", str(tmp_path / "none.jsonl")]) == 1
    assert "cannot read" in capsys.readouterr().err
    inputs = tmp_path / "in.jsonl"
    inputs.write_text(json.dumps(GOOD) + "\n")
    with pytest.raises(SystemExit) as exit_:
        main(["step", str(KHEPERA), "--inputs", str(inputs), "--backend", "fortran"])
    assert exit_.value.code == 2 and "invalid choice: 'fortran'" in capsys.readouterr().err


def test_an_invalid_program_reports_its_diagnostics(tmp_path, capsys):
    program = tmp_path / "bad.bn"
    program.write_text("network bad\nbehavior b { pre nowhere }\n")
    status, out, err = step(tmp_path, capsys, ["{}"], program=program)
    assert status == 1 and out == "" and "error[" in err


def test_the_agent_matches_the_trace(tmp_path, capsys):
    _, out, _ = step(tmp_path, capsys, [json.dumps(GOOD)] * 2)
    agent = Agent(KHEPERA)
    for line in out.splitlines()[1:]:
        record = json.loads(line)
        result = agent.step(GOOD)
        assert result.selected == record["selected"]
        assert result.activation == record["activation"]
        assert result.outputs == record["outputs"]


def test_every_engine_is_forced_by_name_and_gives_the_same_trace(tmp_path, capsys):
    """`--engine` reaches each variant whatever the network's size (Khepera is small: left
    alone it gets the generated kernels and the written-out C loop)."""
    from bndsl.runtime import c_backend
    from bndsl.runtime.backends import ENGINES

    lines = [json.dumps(GOOD), json.dumps({**GOOD, "battery": 900, "in_area": True})]
    traces = {}
    for backend, engines in ENGINES.items():
        if backend == "c" and not c_backend.available():
            continue
        for engine in engines:
            status, out, err = step(tmp_path, capsys, lines, "--backend", backend, "--engine", engine)
            assert (status, err) == (0, ""), (backend, engine, err)
            traces[(backend, engine)] = out
    assert len(set(traces.values())) == 1 and len(traces) >= 2


@pytest.mark.parametrize("extra", [("--backend", "py", "--engine", "unrolled"),
                                   ("--backend", "c", "--engine", "numpy"),
                                   ("--backend", "c", "--engine", "unrolled", "--rule", "maes89")])
def test_an_engine_the_backend_does_not_have_is_a_usage_error(tmp_path, capsys, extra):
    status, out, err = step(tmp_path, capsys, [json.dumps(GOOD)], *extra)
    assert status == 2 and out == ""
    assert "engine" in err and len(err.strip().splitlines()) == 1


def test_step_help_lists_the_engines(capsys):
    with pytest.raises(SystemExit):
        main(["step", "--help"])
    out = capsys.readouterr().out
    for engine in ("numpy", "compiled", "general", "unrolled"):
        assert engine in out
