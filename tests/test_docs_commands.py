"""Every command the README and the tutorial show works as written, from a fresh clone.

The repository's files (tracked and new ones, not ignored: what a clone holds once they are
committed) are copied into a temporary directory, and each document's shell blocks run there
in order, with this environment's
`bnc` first on the PATH; see `tests/docs_commands.py` for how blocks are read.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from docs_commands import blocks, output_matches

ROOT = Path(__file__).resolve().parent.parent
DOCUMENTS = ("README.md", "docs/tutorial.md")
TIMEOUT = 300


@pytest.fixture(scope="module")
def clone(tmp_path_factory) -> Path:
    """The files a fresh clone would hold (tracked and new, not ignored), as they are now."""
    if not (ROOT / ".git").exists() or shutil.which("git") is None:
        pytest.skip("not a git checkout: the documents' commands run in a copy of its files")
    listed = subprocess.run(["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"], cwd=ROOT,
                            check=True, capture_output=True).stdout.decode().split("\0")
    target = tmp_path_factory.mktemp("clone") / "bndsl"
    for name in filter(None, listed):
        source = ROOT / name
        if source.is_file():
            (target / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(source, target / name)
    return target


def _environment() -> dict[str, str]:
    env = dict(os.environ)
    env["PATH"] = str(Path(sys.executable).parent) + os.pathsep + env.get("PATH", "")
    env["COLUMNS"] = "100"
    env.pop("PYTHONPATH", None)
    return env


@pytest.mark.parametrize("document", DOCUMENTS)
def test_every_command_of_the_document_works_as_written(document, clone):
    env = _environment()
    failures = []
    for block in blocks((clone / document).read_text(encoding="utf-8")):
        if block.skip:
            continue
        if block.file:
            path = clone / block.file
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(block.text, encoding="utf-8")
        for command in block.commands:
            if command.text.split()[0] == "make":
                failures.append(f"{document}:{command.line}: `{command.text}` sets up a machine: mark its block "
                                "`<!-- skip: ... -->`")
                continue
            done = subprocess.run(["bash", "-c", command.text], cwd=clone, env=env, capture_output=True,
                                  text=True, timeout=TIMEOUT)
            where = f"{document}:{command.line}: `{command.text}`"
            if done.returncode != command.exit_status:
                failures.append(f"{where} exited {done.returncode}, not {command.exit_status}\n"
                                f"{done.stdout[-2000:]}{done.stderr[-2000:]}")
            elif command.expected is not None:
                actual = (done.stdout + done.stderr).splitlines()
                if not output_matches(command.expected, actual):
                    failures.append(f"{where} printed\n" + "\n".join(actual[:40]) +
                                    "\nexpected\n" + "\n".join(command.expected))
    assert not failures, "\n\n".join(failures)


def test_the_block_reader_understands_the_conventions():
    text = ("<!-- skip: sets up the machine -->\n```sh\nmake demo   # comment\n```\n\n"
            "<!-- file: a.bn -->\n```\nnetwork a\n```\n\n"
            "```sh\nbnc run x.bn \\\n    --world symbolic\n# a note\n```\n\n"
            "```console\n$ bnc check bad.bn   # exit status 1\nbad.bn:1:1: error\n...\nbad.bn: 1 error\n```\n")
    found = blocks(text)
    assert [b.skip for b in found] == ["sets up the machine", None, None, None]
    assert found[1].file == "a.bn" and found[1].text == "network a\n"
    assert [c.text for c in found[2].commands] == ["bnc run x.bn      --world symbolic"]
    command = found[3].commands[0]
    assert (command.text, command.exit_status) == ("bnc check bad.bn", 1)
    assert output_matches(command.expected, ["bad.bn:1:1: error", "  x", "  y", "bad.bn: 1 error"])
    assert not output_matches(command.expected, ["bad.bn:1:1: error", "bad.bn: 2 errors"])
    assert output_matches(["took..."], ["took 3 ms"]) and not output_matches(["took..."], ["it took 3 ms"])


def _shown_commands(skipped: bool) -> dict[str, set[str]]:
    """The `bnc` subcommands each document runs in its shell blocks (or only in skipped ones)."""
    shown: dict[str, set[str]] = {}
    for document in DOCUMENTS:
        for block in blocks((ROOT / document).read_text(encoding="utf-8")):
            if bool(block.skip) != skipped:
                continue
            for command in block.commands:
                words = command.text.split()
                if len(words) > 1 and words[0] == "bnc":
                    shown.setdefault(words[1], set()).add(document)
    return shown


def test_every_subcommand_is_shown_running():
    """A newcomer can try every command from a document, not only read about it (the PDDL
    import once had no runnable example)."""
    from bndsl.cli.main import build_parser

    parser = build_parser()
    commands = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction").choices
    missing = sorted(set(commands) - set(_shown_commands(skipped=False)))
    assert not missing, f"no document runs `bnc {missing[0]}` in a shell block that the tests run"


def test_no_command_hides_outside_a_shell_block():
    """A command shown in a `text` (or untyped) block, or inline in the prose on a shipped
    program, is neither run by this test nor marked as skipped: write it in an `sh` or
    `console` block, with `<!-- skip: ... -->` if it runs for long."""
    hidden = []
    for document in DOCUMENTS:
        for block in blocks((ROOT / document).read_text(encoding="utf-8")):
            if block.language not in ("sh", "console") and not block.file and any(
                    line.lstrip().startswith(("bnc ", "$ bnc ")) for line in block.text.splitlines()):
                hidden.append(f"{document}:{block.line}")
        text = (ROOT / document).read_text(encoding="utf-8")
        for span in re.finditer(r"`(bnc [^`]*)`", text):      # a concrete command in the prose
            if re.search(r"\b(examples|spec)/\S+\.bn\b", span.group(1)):
                hidden.append(f"{document}:{text.count(chr(10), 0, span.start()) + 1} (`{span.group(1)}`)")
    assert not hidden, f"commands outside a shell block: {', '.join(hidden)}"


def test_the_readme_says_how_to_reach_bnc():
    """`make demo` builds .venv but leaves the shell's PATH alone: the set-up block says how
    to put `bnc` on it before the first `bnc` command."""
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    first = text.index("$ bnc ") if "$ bnc " in text else text.index("\nbnc ")
    assert ". .venv/bin/activate" in text[:first]
