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


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="needs /dev/full")
@pytest.mark.parametrize("argv", [["graph", "chain.bn", "--format", "json"], ["fmt", "chain.bn"],
                                  ["run", "chain.bn", "--world", "symbolic", "--json"]])
def test_a_full_stdout_is_one_line(argv):
    """Writing to a full disk (stdout on /dev/full) ends in one line and exit 1, and the
    interpreter's final flush adds nothing."""
    import subprocess
    import sys

    examples = Path(__file__).resolve().parent.parent / "examples"
    with open("/dev/full", "w") as full:
        done = subprocess.run([sys.executable, "-m", "bndsl.cli.main", *argv], cwd=examples, stdout=full,
                              stderr=subprocess.PIPE, text=True, timeout=120)
    assert done.returncode == 1, done.stderr
    assert done.stderr == "bnc: error: cannot write the output: No space left on device\n"


WORLDS = '''
class NumberInputs:
    inputs = 5
    def reset(self, seed): pass
    def observe(self): return {}
    def act(self, outputs): pass

class ListObservation:
    inputs = {}
    def reset(self, seed): pass
    def observe(self): return []
    def act(self, outputs): pass
'''


@pytest.mark.parametrize("world, message", [
    ("NumberInputs", "world `hostile_worlds:NumberInputs`: its `inputs` must map input names to types, not int"),
    ("ListObservation", "observe\\(\\) gave list, not a mapping of input names to values"),
])
def test_a_world_that_breaks_the_protocol_is_one_line(world, message, tmp_path, monkeypatch, capsys):
    import re

    from bndsl.cli.main import main

    (tmp_path / "hostile_worlds.py").write_text(WORLDS)
    monkeypatch.syspath_prepend(str(tmp_path))
    examples = Path(__file__).resolve().parent.parent / "examples"
    assert main(["run", str(examples / "chain.bn"), "--world", f"hostile_worlds:{world}", "--max-ticks", "3"]) == 1
    err = capsys.readouterr().err
    assert "Traceback" not in err and len(err.splitlines()) == 1 and re.search(message, err), err


@pytest.mark.parametrize("damage, message", [
    (("results.json", "[" * 100_000 + "]" * 100_000), r"--resume: .*results\.json is missing or unreadable"),
    (("results.csv", None), r"--resume: cannot read .*results\.csv at line \d+: field larger than field limit"),
])
def test_resume_from_hostile_result_files_is_one_line(damage, message, tmp_path, capsys):
    import re

    from bndsl.cli.main import main

    examples = Path(__file__).resolve().parent.parent / "examples"
    argv = ["sweep", str(examples / "chain.bn"), "--world", "symbolic", "--param", "gamma=20,40", "--trials", "1",
            "--workers", "0", "--out", str(tmp_path / "out")]
    assert main(argv) == 0
    name, text = damage
    target = tmp_path / "out" / name
    if text is None:                          # one quoted field beyond the csv module's limit
        text = target.read_text() + '"' + "a" * 200_000 + '"\n'
    target.write_text(text)
    capsys.readouterr()
    assert main([*argv, "--resume"]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and re.search(message, err), err
