"""One command line: the same options, choices and rules across commands, reproducible
`run --json`, several files for check and fmt, and every option documented."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import pytest

from bndsl.cli.main import build_parser, main
from example_files import VALID_EXAMPLES

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = [str(p) for p in VALID_EXAMPLES]
ROBOT = str(ROOT / "examples" / "two_handed_robot.bn")


def bnc(capsys, *argv: str) -> tuple[int, str, str]:
    try:
        status = main(list(argv))
    except SystemExit as exc:
        status = exc.code
    out, err = capsys.readouterr()
    return status, out, err


DOCUMENTED = ("check", "fmt", "run", "plan", "sweep", "compile", "step", "experiment")
"""The commands held to the help rules here (`graph` and newer commands keep their own)."""


def subparsers() -> dict[str, argparse.ArgumentParser]:
    action = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    return {name: parser for name, parser in action.choices.items() if name in DOCUMENTED}


def test_run_json_is_byte_identical_and_timing_is_opt_in(capsys):
    argv = ("run", ROBOT, "--world", "symbolic", "--plan", "--json", "--seed", "4")
    outputs = [bnc(capsys, *argv)[1] for _ in range(2)]
    assert outputs[0] == outputs[1]
    summary = json.loads(outputs[0])
    assert "ms_per_decision" not in json.dumps(summary) and "timing" not in summary
    status, out, _ = bnc(capsys, *argv, "--timing")
    assert status == 0 and set(json.loads(out)["timing"]) == {"ms_per_decision", "ms_max"}


def test_check_takes_several_files(capsys, tmp_path):
    status, out, _ = bnc(capsys, "check", *EXAMPLES)
    assert status == 0 and len(out.splitlines()) == len(EXAMPLES)
    broken = tmp_path / "broken.bn"
    broken.write_text("network broken\nbehavior b { pre nowhere }\n")
    status, out, _ = bnc(capsys, "check", "--format", "json", EXAMPLES[0], str(broken))
    reports = json.loads(out)
    assert status == 1 and [r["valid"] for r in reports] == [True, False]


def test_fmt_check_diff_and_write_take_several_files(capsys, tmp_path):
    messy = tmp_path / "messy.bn"
    messy.write_text("network   messy\nsensor a\ngoal g = a\nbehavior b {  add a }\n")
    clean = tmp_path / "clean.bn"
    status, out, _ = bnc(capsys, "fmt", str(messy))
    clean.write_text(out)
    status, _, err = bnc(capsys, "fmt", "--check", str(clean), str(messy))
    assert status == 1 and err.strip() == f"{messy}: would be reformatted"
    status, out, _ = bnc(capsys, "fmt", "--diff", str(clean), str(messy))
    assert status == 1 and out.startswith(f"--- {messy} (as written)") and "+network messy" in out
    assert bnc(capsys, "fmt", "--write", str(clean), str(messy))[0] == 0
    assert messy.read_text() == clean.read_text()
    assert bnc(capsys, "fmt", "--check", str(clean), str(messy))[0] == 0


def test_shared_options_have_the_same_choices_and_help_everywhere():
    seen: dict[str, tuple] = {}
    for name, parser in subparsers().items():
        for action in parser._actions:
            if isinstance(action, argparse._HelpAction):
                continue
            assert action.help, f"bnc {name} {action.option_strings or action.dest} has no help text"
            for option in ("--backend", "--layout", "--score", "--seed", "--world-option", "--depth", "--breadth"):
                if option in action.option_strings:
                    shape = (tuple(action.option_strings), action.choices, getattr(action.type, "__name__", None),
                             action.help if option not in ("--seed",) else None)
                    assert seen.setdefault(option, shape) == shape, f"bnc {name} {option} differs"
    assert {"--backend", "--layout", "--score", "--seed"} <= set(seen)


def test_options_with_a_value_state_their_default():
    for name, parser in subparsers().items():
        for action in parser._actions:
            takes_value = action.option_strings and action.nargs != 0 and not action.required
            if takes_value and action.default not in (None, [], argparse.SUPPRESS):
                assert "default" in action.help, f"bnc {name} {action.option_strings[0]}: no stated default"


def test_sweep_help_suggests_only_options_that_exist(capsys):
    status, out, _ = bnc(capsys, "sweep", "--help")
    assert status == 0 and "layout=maze" not in out and "--layout" in out


def test_version(capsys):
    status, out, _ = bnc(capsys, "--version")
    assert status == 0 and out.startswith("bnc (bndsl) ")


@pytest.mark.parametrize("suffix, magic", [(".png", b"\x89PNG"), (".svg", b"<?xml")])
def test_plan_draws_the_tree_to_a_picture(capsys, tmp_path, suffix, magic):
    picture = tmp_path / f"tree{suffix}"
    status, out, _ = bnc(capsys, "plan", ROBOT, "--depth", "3", "-o", str(picture))
    assert status == 0 and out == "" and picture.read_bytes().startswith(magic)
    if suffix == ".svg":
        text = picture.read_text()
        assert "chosen path" in text and "pick_up_sander" in text
    status, _, _ = bnc(capsys, "plan", ROBOT, "--depth", "3", "--format", "json", "-o", str(tmp_path / "tree.json"))
    assert status == 0 and json.loads((tmp_path / "tree.json").read_text())["depth"] == 3
