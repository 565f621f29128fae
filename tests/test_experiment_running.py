"""`bnc experiment` under rule ebn counts the behaviors that ran beside the selections
(``running``, ``running_behaviors``; spec/khepera.md section 5): in the paper's comparison
of a network with itself planning, and in `--versus`, where a single-winner program's
behaviors run equal its selections; and beside the symbolic world's optimum its
concurrent optimum.  Single-winner experiments carry none of these keys."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest

from test_plan_ebn_views import FETCH_AND_WATCH   # tick 1 runs approach + look, tick 2 grab

from bndsl.cli.main import main

ROOT = Path(__file__).resolve().parent.parent


def experiment(capsys, out: Path, *args: str) -> str:
    assert main(["experiment", *args, "--trials", "2", "--seed", "3", "--workers", "0", "--no-plots",
                 "--out", str(out)]) == 0
    return capsys.readouterr().out


def test_ebn_trials_count_every_behavior_of_each_running_set(tmp_path, capsys) -> None:
    source = tmp_path / "fw.bn"
    source.write_text(FETCH_AND_WATCH)
    table = experiment(capsys, tmp_path / "out", str(source), "--world", "symbolic")
    document = json.loads((tmp_path / "out" / "results.json").read_text())
    for trial in document["trials"]:          # both conditions run approach + look, then grab
        assert (trial["selections"], trial["ticks"], trial["running"]) == (2, 2, 3)
        assert trial["behaviors"] == {"approach": 1, "grab": 1, "retreat": 0, "look": 0}
        assert trial["running_behaviors"] == {"approach": 1, "grab": 1, "retreat": 0, "look": 1}
    for condition in document["statistics"]["conditions"].values():
        assert condition["median"] == 2 and condition["running"]["median"] == 3
    assert "behaviors run (rule ebn" in table and "network alone median 3.0" in table
    # the world's optimum, one behavior a step, and the fewest ticks of concurrent sets
    assert [(t["optimum"], t["concurrent_optimum"]) for t in document["trials"]] == [(3, 2), (None, None)] * 2
    assert document["statistics"]["concurrent_optimum"] == {"n": 2, "mean": 2.0, "median": 2}
    assert "concurrent optimum (fewest ticks running sets of behaviors, rule ebn): mean 2.00 over 2 trials" in table
    rows = list(csv.DictReader((tmp_path / "out" / "results.csv").open()))
    assert [(r["network_running"], r["planning_running"]) for r in rows] == [("3", "3"), ("3", "3")]
    assert [r["concurrent_optimum"] for r in rows] == ["2", "2"]


def test_single_winner_trials_have_no_running_counts(tmp_path, capsys) -> None:
    table = experiment(capsys, tmp_path / "out", str(ROOT / "examples" / "two_handed_robot.bn"),
                       "--world", "symbolic")
    document = json.loads((tmp_path / "out" / "results.json").read_text())
    assert all("running" not in t and "running_behaviors" not in t and "concurrent_optimum" not in t
               for t in document["trials"])
    assert "concurrent_optimum" not in document["statistics"]
    assert all("running" not in c for c in document["statistics"]["conditions"].values())
    assert "behaviors run" not in table and "running" not in (tmp_path / "out" / "results.csv").read_text()


def test_versus_an_ebn_program_compares_the_behaviors_that_ran(tmp_path, capsys) -> None:
    table = experiment(capsys, tmp_path / "out", str(ROOT / "examples" / "khepera.bn"), "--versus",
                       str(ROOT / "examples" / "khepera_ebn.bn"), "--world", "khepera")
    document = json.loads((tmp_path / "out" / "results.json").read_text())
    assert list(document["statistics"]["measures"]) == ["selections", "ticks", "collisions", "running"]
    for row in document["trials"]:
        if row["condition"] == "khepera":     # one behavior per selection
            assert row["running"] == row["selections"] and "running_behaviors" not in row
        else:                                 # the charger runs beside the wheels' behavior
            assert row["running"] == sum(row["running_behaviors"].values()) > row["selections"]
            assert row["running_behaviors"]["recharge_battery"] >= 1
    assert any(line.startswith("running ") for line in table.splitlines())
    header = (tmp_path / "out" / "results.csv").read_text().splitlines()[0]
    assert header.endswith(",collisions,running")
    # no collisions in either arm: the ratio 0 / 0 is undefined, null in strict JSON and `-` in the table
    strict = json.loads((tmp_path / "out" / "results.json").read_text(),
                        parse_constant=lambda token: pytest.fail(f"results.json holds {token}"))
    assert strict["statistics"]["measures"]["collisions"]["ratio_of_medians"]["value"] is None
    assert next(line for line in table.splitlines() if line.startswith("collisions")).split()[7] == "-"


def test_versus_two_single_winner_programs_keeps_three_measures(tmp_path, capsys) -> None:
    renamed = tmp_path / "khepera_copy.bn"
    text = (ROOT / "examples" / "khepera.bn").read_text()
    renamed.write_text(text.replace("network khepera", "network khepera_copy", 1))
    experiment(capsys, tmp_path / "out", str(ROOT / "examples" / "khepera.bn"), "--versus", str(renamed),
               "--world", "khepera", "--max-ticks", "200")
    document = json.loads((tmp_path / "out" / "results.json").read_text())
    assert list(document["statistics"]["measures"]) == ["selections", "ticks", "collisions"]
    assert all("running" not in row for row in document["trials"])
