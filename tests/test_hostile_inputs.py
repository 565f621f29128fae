"""The hostile-input corpus (`tests/hostile/cases.toml`): every reproducer of a bad input
file or command line gives its documented exit status and one clear line, no traceback."""

from __future__ import annotations

from pathlib import Path

import pytest

from command_corpus import load_corpus, run_case

CASES = load_corpus(Path(__file__).resolve().parent / "hostile" / "cases.toml")


@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_hostile_case(case, tmp_path, capsys):
    run_case(case, tmp_path, capsys)
