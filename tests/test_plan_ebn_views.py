"""`bnc plan` under rule ebn names a node's whole step: the running set of the parent's
tick when the node's behavior is its first (spec/planner.md section 1), in the text tree,
the DOT labels, the chosen line, the JSON (``running``) and a planned run's trace tree
records; other rules keep one name."""

from __future__ import annotations

import json
from pathlib import Path

import jsonschema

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


FETCH_AND_WATCH = """
network fetch_and_watch
params { rule = ebn }
resource wheels = 1
resource camera = 1
sensor near
sensor holding
sensor seen
goal holding importance 1
goal seen importance 0.5
behavior approach { pre not near  add near  uses wheels }
behavior grab { pre near, not holding  add holding  uses wheels }
behavior retreat { pre holding  del near  uses wheels }
behavior look { pre not seen  add seen  uses camera }
"""
"""In the symbolic world tick 1 runs approach + look (nothing is true), tick 2 grab."""


def without_pruned(node: dict) -> dict:
    return {key: ([without_pruned(c) for c in value] if key == "children" else value)
            for key, value in node.items() if key != "pruned"}


def test_a_planned_runs_tree_records_name_each_nodes_running_set(tmp_path, capsys) -> None:
    source, trace = tmp_path / "fw.bn", tmp_path / "fw.jsonl"
    source.write_text(FETCH_AND_WATCH)
    assert main(["run", str(source), "--world", "symbolic", "--plan", "--trace", str(trace)]) == 0
    capsys.readouterr()
    records = [json.loads(line) for line in trace.read_text().splitlines()]
    validator = jsonschema.Draft202012Validator(json.loads((ROOT / "spec" / "trace.schema.json").read_text()))
    for record in records:
        validator.validate(record)
    (tree,) = [r for r in records if r.get("record") == "tree"]
    assert tree["sequence"] == ["approach", "grab"]
    assert tree["running"] == [["approach", "look"], ["grab"]]
    approach, look = tree["root"]["children"]
    assert "running" not in tree["root"]
    assert approach["running"] == ["approach", "look"] and look["running"] == ["look"]
    assert [t["running"] for t in records if "record" not in t] == tree["running"]
    # the same tree as `bnc plan` prints from the same state, pruned behaviors aside
    document = json.loads(plan(capsys, source, "--depth", "8", "--format", "json"))
    assert document["running"] == tree["running"]
    assert document["tree"] == without_pruned(tree["root"])


def test_a_single_winner_runs_tree_records_carry_no_running(tmp_path, capsys) -> None:
    trace = tmp_path / "robot.jsonl"
    assert main(["run", str(ROOT / "examples" / "two_handed_robot.bn"), "--world", "symbolic", "--plan",
                 "--trace", str(trace)]) == 0
    capsys.readouterr()
    trees = [r for r in map(json.loads, trace.read_text().splitlines()) if r.get("record") == "tree"]
    assert trees and all("running" not in t and "running" not in t["root"]["children"][0] for t in trees)
