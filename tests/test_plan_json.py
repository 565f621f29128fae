"""`bnc plan --format json` prints the bytes recorded in tests/plan_json/ (with the build's
milliseconds, the one wall-clock figure, masked): the tree serialisation it shares with
the traces' tree records (`runtime.trace_tree`) keeps its output as it was."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from bndsl.cli.main import main

ROOT = Path(__file__).resolve().parent.parent
KHEPERA_INPUTS = {"ir": [800.0, 0, 0, 0, 0, 0, 0, 0], "light": [480] * 8, "battery": 300.0, "light_dist": 900.0,
                  "in_area": False}
CASES = {
    "two_handed_robot-depth3": ["two_handed_robot.bn", "--depth", "3"],
    "two_handed_robot-paper": ["two_handed_robot.bn", "--depth", "2", "--score", "paper"],
    "blocks_world-depth4": ["blocks_world.bn", "--depth", "4"],
    "khepera-inputs": ["khepera.bn", "--depth", "2", "--inputs", json.dumps(KHEPERA_INPUTS)],
}


@pytest.mark.parametrize("name", CASES)
def test_plan_json_prints_the_recorded_bytes(name, capsys):
    program, *options = CASES[name]
    assert main(["plan", str(ROOT / "examples" / program), *options, "--format", "json"]) == 0
    out = capsys.readouterr().out
    assert re.search(r'\n  "ms": [0-9.]+,\n', out)
    masked = re.sub(r'"ms": [0-9.e+-]+', '"ms": 0.0', out)
    assert masked == (ROOT / "tests" / "plan_json" / f"{name}.json").read_text(encoding="utf-8")


def test_inputs_naming_a_file_without_the_at_sign_says_how_to_read_it(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "in.jsonl").write_text(json.dumps(KHEPERA_INPUTS) + "\n")
    assert main(["plan", str(ROOT / "examples" / "khepera.bn"), "--inputs", "in.jsonl"]) == 1
    assert "write --inputs @in.jsonl" in capsys.readouterr().err
    assert main(["plan", str(ROOT / "examples" / "khepera.bn"), "--depth", "2", "--inputs", "@in.jsonl"]) == 0
