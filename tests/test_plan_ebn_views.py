"""`bnc plan` under rule ebn names a node's whole step: the running set of the parent's
tick when the node's behavior is its first (spec/planner.md section 1), in the text tree,
the DOT labels, the chosen line and the JSON (``running``); other rules keep one name."""

from __future__ import annotations

import json
from pathlib import Path

from test_ebn_concurrency import DRIVE_AND_CHARGE   # drive and charge run together every tick

from bndsl.cli.main import main

ROOT = Path(__file__).resolve().parent.parent


def plan(capsys, path: Path, *options: str) -> str:
    assert main(["plan", str(path), "--depth", "2", *options]) == 0
    return capsys.readouterr().out


def test_the_text_tree_shows_the_running_set_of_each_step(tmp_path, capsys) -> None:
    source = tmp_path / "dc.bn"
    source.write_text(DRIVE_AND_CHARGE)
    lines = plan(capsys, source).splitlines()
    assert lines[2].startswith("├── * drive + charge  a=0.8")
    assert lines[3].startswith("│   ├── * drive + charge  a=1.2")
    assert any(line.startswith("└──   charge  a=0.8") for line in lines)
    assert lines[-1] == "chosen: drive + charge -> drive + charge"


def test_json_and_dot_carry_the_running_set(tmp_path, capsys) -> None:
    source = tmp_path / "dc.bn"
    source.write_text(DRIVE_AND_CHARGE)
    document = json.loads(plan(capsys, source, "--format", "json"))
    assert document["sequence"] == ["drive", "drive"]
    assert document["running"] == [["drive", "charge"], ["drive", "charge"]]
    first, second = document["tree"]["children"]
    assert "running" not in document["tree"]
    assert (first["behavior"], first["running"]) == ("drive", ["drive", "charge"])
    assert (second["behavior"], second["running"]) == ("charge", ["charge"])
    dot = plan(capsys, source, "--format", "dot")
    assert '[label="B1,1: drive + charge\\na=0.8"' in dot and '[label="B1,2: charge\\na=0.8' in dot


def test_single_winner_rules_keep_one_name_and_no_running_key(capsys) -> None:
    document = json.loads(plan(capsys, ROOT / "examples" / "two_handed_robot.bn", "--format", "json"))
    assert "running" not in document and "running" not in document["tree"]["children"][0]
    assert " + " not in plan(capsys, ROOT / "examples" / "two_handed_robot.bn")
