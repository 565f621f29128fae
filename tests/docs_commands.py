"""The shell blocks of a Markdown document, read as a newcomer would type them.

Conventions (what `tests/test_docs_commands.py` runs, in order, in a fresh clone):

* A ```` ```sh ```` block is a list of commands, one per line (a trailing `\\` continues a
  command); each must exit 0.
* A ```` ```console ```` block holds `$ COMMAND` lines, each followed by the output it
  prints.  The output must match line by line (trailing spaces ignored); a line `...`
  stands for any number of lines, and a line ending in `...` for any line that starts with
  the text before it (figures that vary, such as timings).  A command that should fail says so in a trailing
  comment, `$ bnc check examples/broken.bn        # exit status 1`.
* `<!-- file: PATH -->` just before a block writes the block's text to PATH first (the
  tutorial's programs), and `<!-- skip: REASON -->` just before a block leaves it out —
  for the commands that set up the machine (`make ...`), start servers or run for minutes.
"""

from __future__ import annotations

import re
import textwrap
from dataclasses import dataclass, field

FENCE = re.compile(r"^([ \t]*)```(\S*)[^\n]*\n(.*?)^\1```[ \t]*$", re.S | re.M)
MARK = re.compile(r"<!--\s*(file|skip):\s*(.*?)\s*-->\s*$")
EXIT = re.compile(r"\s+#\s*exit status (\d+)\s*$")


@dataclass
class Command:
    text: str
    line: int                      # where it stands in the document
    exit_status: int = 0
    expected: list[str] | None = None   # None: output not checked


@dataclass
class Block:
    language: str
    line: int
    text: str
    file: str | None = None
    skip: str | None = None
    commands: list[Command] = field(default_factory=list)


def blocks(markdown: str) -> list[Block]:
    """Every fenced block with its marks; shell blocks also with their commands."""
    found = []
    for match in FENCE.finditer(markdown):
        line = markdown.count("\n", 0, match.start()) + 1
        before = markdown[: match.start()].rstrip("\n").rsplit("\n", 1)[-1]
        block = Block(match.group(2), line, textwrap.dedent(match.group(3)))
        mark = MARK.search(before)
        if mark:
            setattr(block, mark.group(1), mark.group(2))
        if block.language == "sh":
            block.commands = _sh_commands(block.text, line + 1)
        elif block.language == "console":
            block.commands = _console_commands(block.text, line + 1)
        found.append(block)
    return found


def _split_exit(text: str) -> tuple[str, int]:
    match = EXIT.search(text)
    return (text[: match.start()], int(match.group(1))) if match else (text, 0)


def _sh_commands(text: str, first_line: int) -> list[Command]:
    commands, pending, start = [], "", first_line
    for offset, raw in enumerate(text.splitlines()):
        if not pending:
            start = first_line + offset
        if raw.rstrip().endswith("\\"):
            pending += raw.rstrip()[:-1] + " "
            continue
        whole = (pending + raw).strip()
        pending = ""
        if whole and not whole.startswith("#"):
            command, status = _split_exit(whole)
            commands.append(Command(command.strip(), start, status))
    return commands


def _console_commands(text: str, first_line: int) -> list[Command]:
    commands: list[Command] = []
    for offset, raw in enumerate(text.splitlines()):
        if raw.startswith("$ "):
            command, status = _split_exit(raw[2:])
            commands.append(Command(command.strip(), first_line + offset, status, []))
        elif commands:
            commands[-1].expected.append(raw.rstrip())
    return commands


def output_matches(expected: list[str], actual: list[str]) -> bool:
    """Line-by-line equality where an expected `...` line matches any run of lines."""
    expected = list(expected)
    while expected and expected[-1] == "":
        expected.pop()
    actual = [line.rstrip() for line in actual]
    while actual and actual[-1] == "":
        actual.pop()

    memo: dict[tuple[int, int], bool] = {}

    def match(i: int, j: int) -> bool:
        key = (i, j)
        if key not in memo:
            if i == len(expected):
                memo[key] = j == len(actual)
            elif expected[i] == "...":
                memo[key] = any(match(i + 1, k) for k in range(j, len(actual) + 1))
            else:
                memo[key] = j < len(actual) and _line_matches(expected[i], actual[j]) and match(i + 1, j + 1)
        return memo[key]

    return match(0, 0)


def _line_matches(expected: str, actual: str) -> bool:
    if expected.endswith("...") and len(expected) > 3:
        return actual.startswith(expected[:-3])
    return actual == expected
