"""A runner for corpora of command-line cases: input files, a `bnc` command, the expected
exit status and a pattern its one-line message must match, and never a traceback.

A corpus is a TOML file of ``[[case]]`` tables::

    [[case]]
    name = "deeply nested input"              # the test id
    argv = ["step", "{examples}/khepera.bn", "--inputs", "{tmp}/in.jsonl"]
    status = 1
    stderr = 'in\\.jsonl:1: values nest more than \\d+ deep'   # a regular expression (search)
    files = [{ path = "in.jsonl", parts = [["[", 100000], ["]", 100000]] }]

``{tmp}`` is a fresh directory per case, ``{examples}`` the shipped examples.  A file is
``text`` or ``parts`` (each ``[text, times]``, concatenated), so large hostile inputs stay a
line of TOML.  The command runs in-process through `bndsl.cli.main.main` (argparse's
SystemExit counts as its status); stderr must hold no ``Traceback`` and, when the status
is not 0, exactly one line that starts with ``bnc: error:``, is a
diagnostic or a located ``FILE:LINE:COL: error:`` (a PDDL file's).  ``stdout``, when given, is a pattern searched in stdout.
"""

from __future__ import annotations

import re
import tomllib
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"


@dataclass(frozen=True)
class Case:
    name: str
    argv: tuple[str, ...]
    status: int
    stderr: str
    files: tuple[dict, ...] = ()
    stdout: str | None = None


def load_corpus(path: Path) -> list[Case]:
    data = tomllib.loads(path.read_text(encoding="utf-8"))
    return [Case(c["name"], tuple(c["argv"]), c["status"], c.get("stderr", ""), tuple(c.get("files", ())),
                 c.get("stdout")) for c in data["case"]]


def _materialize(case: Case, tmp: Path) -> None:
    for spec in case.files:
        text = spec["text"] if "text" in spec else "".join(part * times for part, times in spec["parts"])
        target = tmp / spec["path"]
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_text(text, encoding="utf-8")


def run_case(case: Case, tmp: Path, capsys) -> tuple[int, str, str]:
    """Run ``case`` and assert its expectations; returns (status, stdout, stderr)."""
    from bndsl.cli.main import main

    _materialize(case, tmp)
    argv = [a.replace("{tmp}", str(tmp)).replace("{examples}", str(EXAMPLES)) for a in case.argv]
    try:
        status = main(argv)
    except SystemExit as exc:
        status = exc.code if isinstance(exc.code, int) else 1
    out, err = capsys.readouterr()
    assert "Traceback" not in err and "Traceback" not in out, err
    assert status == case.status, f"exit {status}, expected {case.status}: {err}"
    assert re.search(case.stderr, err), f"{case.stderr!r} not in stderr: {err}"
    if case.stdout is not None:
        assert re.search(case.stdout, out), f"{case.stdout!r} not in stdout: {out}"
    if status != 0:
        errors = [line for line in err.splitlines()
                  if line.startswith("bnc: error:") or ": error[BN" in line or re.match(r"\S+:\d+:\d+: error: ", line)]
        assert len(errors) == 1, err
    return status, out, err
