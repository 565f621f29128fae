"""The hostile-program corpus: `tests/reproducers/*.bn`, each run through real commands.

Each file's header says what it reproduces and, per command, what must happen:

    # run: bnc step {file} --inputs {inputs} --backend c
    # status: 1
    # match: :4:8: error\\[BN0502\\]
    # builds: {out}
    # input: {"x": 1}

``{file}`` is the program, ``{inputs}`` a file of its ``# input:`` lines, ``{out}`` a fresh
directory.  The command runs in-process (an exception escaping `bnc` fails the test, as
a traceback would fail a user); it must exit with the status, print something matching
the pattern (a regular expression, searched in stdout and stderr together), and never
print a traceback.  ``# builds: DIR`` compiles and links every `.c` written to DIR with
the C backend's warning flags (`-Werror -pedantic`).
"""

from __future__ import annotations

import contextlib
import io
import re
import shlex
import subprocess
from dataclasses import dataclass, field
from pathlib import Path

import pytest

from bndsl.cli.main import main
from bndsl.runtime import c_backend

CORPUS = Path(__file__).resolve().parent / "reproducers"


@dataclass
class Run:
    command: str
    status: int | None = None
    patterns: list[str] = field(default_factory=list)
    builds: str | None = None


def read_header(path: Path) -> tuple[list[Run], list[str]]:
    runs: list[Run] = []
    inputs: list[str] = []
    for line in path.read_text(encoding="utf-8").lstrip("\ufeff").splitlines():
        if not line.startswith("#"):
            break
        key, _, value = line[1:].strip().partition(": ")
        if key == "run":
            runs.append(Run(value.removeprefix("bnc ")))
        elif key == "status":
            runs[-1].status = int(value)
        elif key == "match":
            runs[-1].patterns.append(value)
        elif key == "builds":
            runs[-1].builds = value
        elif key == "input":
            inputs.append(value)
    return runs, inputs


def bnc(argv: list[str]) -> tuple[int, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            status = main(argv)
        except SystemExit as exit_:        # argparse's usage errors
            status = exit_.code
    return status, out.getvalue() + err.getvalue()


def build(directory: Path) -> None:
    if not c_backend.available():
        pytest.skip("no C compiler")
    sources = sorted(str(p) for p in directory.glob("*.c"))
    assert sources, f"nothing to build in {directory}"
    result = subprocess.run([c_backend.compiler(), *c_backend.CC_FLAGS, *sources, "-lm", "-o",
                             str(directory / "program")], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr


@pytest.mark.parametrize("path", sorted(CORPUS.glob("*.bn")), ids=lambda p: p.stem)
def test_reproducer(path: Path, tmp_path: Path) -> None:
    runs, inputs = read_header(path)
    assert runs and all(r.status is not None and r.patterns for r in runs), f"{path.name}: incomplete header"
    (tmp_path / "inputs.jsonl").write_text("".join(line + "\n" for line in inputs))
    for k, run in enumerate(runs):
        out = tmp_path / f"out{k}"
        values = {"file": str(path), "inputs": str(tmp_path / "inputs.jsonl"), "out": str(out)}
        if run.command.split()[0] != "step" or "--backend c" not in run.command or c_backend.available():
            status, printed = bnc([part.format(**values) for part in shlex.split(run.command)])
            assert "Traceback" not in printed, printed
            assert status == run.status, f"bnc {run.command}: exit {status}\n{printed[-3000:]}"
            for pattern in run.patterns:
                assert re.search(pattern, printed), f"bnc {run.command}: no match for {pattern!r} in\n{printed[-3000:]}"
            assert len(printed) < 100_000, "the report is not bounded"
        if run.builds:
            build(Path(run.builds.format(**values)))


def test_corpus_is_named_and_numbered() -> None:
    numbers = [p.name[:3] for p in CORPUS.glob("*.bn")]
    assert len(numbers) >= 20 and len(set(numbers)) == len(numbers)
    assert all(re.fullmatch(r"\d{3}_[a-z0-9_]+\.bn", p.name) for p in CORPUS.glob("*.bn"))
