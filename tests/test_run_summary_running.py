"""`bnc run --json` under rule ebn reports each selection's whole running set (`running`,
beside `sequence`, which keeps the selected behavior for single-winner tools); the other
rules' summaries carry no such key."""

from __future__ import annotations

import json
from pathlib import Path

from test_ebn_concurrency import DRIVE_AND_CHARGE   # drive and charge run together every tick

from bndsl.cli.main import main

ROOT = Path(__file__).resolve().parent.parent


def summary(capsys, *arguments: str) -> dict:
    assert main(["run", *arguments, "--json"]) == 0
    return json.loads(capsys.readouterr().out.splitlines()[-1])


def test_an_ebn_summary_lists_every_running_set_beside_the_sequence(tmp_path, capsys) -> None:
    source = tmp_path / "dc.bn"
    source.write_text(DRIVE_AND_CHARGE)
    document = summary(capsys, str(source), "--world", "symbolic", "--max-ticks", "2")
    assert document["sequence"] == ["drive", "drive"]
    assert document["running"] == [["drive", "charge"], ["drive", "charge"]]
    keys = list(document)
    assert keys[:7] == ["ticks", "selections", "sequence", "goals", "achieved", "stop", "running"]


def test_the_khepera_ebn_summary_pairs_running_with_sequence(capsys) -> None:
    document = summary(capsys, str(ROOT / "examples" / "khepera_ebn.bn"), "--world", "khepera",
                       "--max-ticks", "12", "--seed", "3")
    assert len(document["running"]) == len(document["sequence"]) == document["selections"]
    assert [steps[0] for steps in document["running"]] == document["sequence"]


def test_single_winner_summaries_have_no_running_key(capsys) -> None:
    document = summary(capsys, str(ROOT / "examples" / "two_handed_robot.bn"), "--world", "symbolic")
    assert "running" not in document and document["sequence"]


def test_verbose_lists_each_tick_with_its_running_set(tmp_path, capsys) -> None:
    source = tmp_path / "dc.bn"
    source.write_text(DRIVE_AND_CHARGE)
    assert main(["run", str(source), "--world", "symbolic", "--max-ticks", "2", "--verbose"]) == 0
    assert capsys.readouterr().out.splitlines()[:2] == ["   1  drive + charge", "   2  drive + charge"]
