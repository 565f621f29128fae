"""The README's examples work: its `.bn` program checks and its Python example runs."""

from __future__ import annotations

import re
from pathlib import Path

import bndsl

README = (Path(__file__).resolve().parent.parent / "README.md").read_text()


def code_block_after(heading: str, language: str = "") -> str:
    section = README[README.index(heading):]
    match = re.search(r"```" + language + r"\n(.*?)```", section, re.S)
    assert match, f"no code block after {heading!r}"
    return match.group(1)


def test_the_network_example_checks_without_diagnostics():
    network, diagnostics = bndsl.check_source(code_block_after("## A network"), "README.md")
    assert network is not None and diagnostics == []
    assert [b.name for b in network.behaviors] == ["avoid_obstacles", "go_straight"]


def test_the_embedding_example_runs(capsys, monkeypatch):
    monkeypatch.chdir(Path(__file__).resolve().parent.parent)
    exec(compile(code_block_after("## Embedding the interpreter", "python"), "README.md", "exec"), {})
    printed = capsys.readouterr().out.split()
    assert len(printed) == 4
