"""PDDL text in, the `pddl` package's domain and problem out, or one located error.

The `pddl` package (lark-based, like our own front end) parses the files; this module
adds what a user needs around it: requirements outside the STRIPS fragment that
`bnc import` grounds are refused before parsing, with the file position of the
requirement's name, and parse errors become one line with the position lark reports.
The package's objects are sets, so the order of actions and objects in the files is
recovered here from the text: the written network keeps the order the author chose.
"""

from __future__ import annotations

import re
import sys
from dataclasses import dataclass
from pathlib import Path

SUPPORTED_REQUIREMENTS = (":strips", ":typing", ":negative-preconditions", ":equality")

EXIT_INVALID = 1
EXIT_UNSUPPORTED = 2


@dataclass
class PddlError(Exception):
    """One problem with the input, at a file position; ``status`` is the exit status
    (2 for a requirement outside the supported fragment, 1 for anything else)."""

    path: str
    line: int
    column: int
    message: str
    status: int = EXIT_INVALID

    def __str__(self) -> str:
        return f"{self.path}:{self.line}:{self.column}: error: {self.message}"


@dataclass
class SourceFile:
    """A PDDL file's text, with positions computed on demand."""

    path: str
    text: str

    def position(self, offset: int) -> tuple[int, int]:
        line = self.text.count("\n", 0, offset) + 1
        column = offset - (self.text.rfind("\n", 0, offset) + 1) + 1
        return line, column

    def error(self, offset: int, message: str, status: int = EXIT_INVALID) -> PddlError:
        line, column = self.position(max(offset, 0))
        return PddlError(self.path, line, column, message, status)

    def code(self) -> str:
        """The text with comments blanked out (same length, so offsets still hold)."""
        return re.sub(r";[^\n]*", lambda m: " " * len(m.group()), self.text)

    def find(self, pattern: str, start: int = 0, end: int | None = None) -> int:
        """Offset of the first match of ``pattern`` (case-insensitive) outside comments, or -1."""
        match = re.compile(pattern, re.IGNORECASE).search(self.code(), start, end if end is not None else len(self.text))
        return match.start() if match else -1


def read_file(path: str | Path) -> SourceFile:
    """The file's text, read within the limit of a program (`/dev/zero` has no end)."""
    from bndsl.frontend import MAX_SOURCE_BYTES

    try:
        with open(path, "rb") as handle:
            data = handle.read(MAX_SOURCE_BYTES + 1)
        if len(data) > MAX_SOURCE_BYTES:
            raise PddlError(str(path), 1, 1, f"larger than {MAX_SOURCE_BYTES} bytes (the limit for an input file)")
        return SourceFile(str(path), data.decode("utf-8"))
    except FileNotFoundError:
        raise PddlError(str(path), 1, 1, "no such file") from None
    except IsADirectoryError:
        raise PddlError(str(path), 1, 1, "is a directory, not a PDDL file") from None
    except UnicodeDecodeError as exc:
        raise PddlError(str(path), 1, 1, f"not UTF-8 text (byte {exc.start})") from None
    except OSError as exc:
        raise PddlError(str(path), 1, 1, f"cannot read: {exc.strerror}") from None


def check_requirements(source: SourceFile) -> None:
    """Refuse any declared requirement outside `SUPPORTED_REQUIREMENTS`, at its position."""
    code = source.code()
    for block in re.finditer(r"\(\s*:requirements\b([^)]*)\)", code, re.IGNORECASE):
        for word in re.finditer(r"\S+", block.group(1)):
            name = word.group().lower()
            if name not in SUPPORTED_REQUIREMENTS:
                raise source.error(block.start(1) + word.start(),
                                   f"unsupported PDDL requirement `{name}` (bnc import grounds "
                                   f"{', '.join(SUPPORTED_REQUIREMENTS)})", EXIT_UNSUPPORTED)


def _parse(parser_class, source: SourceFile):
    """Run one of the package's parsers; its errors become a located `PddlError`."""
    from lark.exceptions import UnexpectedInput

    limit = getattr(sys, "tracebacklimit", None)     # the package changes it while parsing
    try:
        return parser_class()(source.text)
    except UnexpectedInput as exc:
        line, column = getattr(exc, "line", 1), getattr(exc, "column", 1)
        token = getattr(exc, "token", None)
        what = f"unexpected `{token}`" if token else "unexpected input"
        raise PddlError(source.path, max(line, 1), max(column, 1), f"PDDL syntax error: {what}") from None
    except RecursionError:
        raise source.error(0, "PDDL nests too deeply to parse") from None
    except Exception as exc:                          # the package's own checks (types, names)
        text = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        missing = re.search(r"Missing PDDL requirement, (:[\w-]+) not found", text)
        if missing:
            raise _undeclared(source, missing.group(1).lower()) from None
        raise source.error(0, f"invalid PDDL: {text}") from None
    finally:
        if limit is None:
            if hasattr(sys, "tracebacklimit"):
                del sys.tracebacklimit
        else:
            sys.tracebacklimit = limit


# The keyword that needs each requirement the package checks for (first use is reported).
_KEYWORDS = {
    ":equality": r"\(\s*=", ":negative-preconditions": r"\(\s*not\b", ":typing": r"\s-\s",
    ":disjunctive-preconditions": r"\(\s*(?:or|imply)\b", ":universal-preconditions": r"\(\s*forall\b",
    ":existential-preconditions": r"\(\s*exists\b", ":quantified-preconditions": r"\(\s*(?:forall|exists)\b",
    ":conditional-effects": r"\(\s*(?:when|forall)\b", ":non-deterministic": r"\(\s*oneof\b",
    ":derived-predicates": r"\(\s*:derived\b", ":numeric-fluents": r"\(\s*(?:increase|decrease|assign)\b",
    ":action-costs": r"\(\s*(?:increase|total-cost)\b",
}


def _undeclared(source: SourceFile, requirement: str) -> PddlError:
    """A construct used without its requirement: declare it (if bnc import grounds it) or
    drop it (if not), at the construct's first use."""
    pattern = _KEYWORDS.get(requirement)
    offset = source.find(pattern, max(source.find(r"\(\s*:(?:predicates|init)\b"), 0)) if pattern else -1
    offset = offset if offset >= 0 else 0
    word = re.match(r"\(?\s*([^\s()]+)", source.code()[offset:offset + 40]) if pattern else None
    what = f"`{word.group(1)}`" if word else "the domain"
    if requirement in SUPPORTED_REQUIREMENTS:
        return source.error(offset, f"{what} needs the PDDL requirement `{requirement}`: add it to `:requirements`")
    return source.error(offset, f"{what} needs the PDDL requirement `{requirement}`, which bnc import does not "
                                f"support (it grounds {', '.join(SUPPORTED_REQUIREMENTS)})", EXIT_UNSUPPORTED)


def parse_domain(source: SourceFile):
    from pddl.parser.domain import DomainParser

    check_requirements(source)
    return _parse(DomainParser, source)


def parse_problem(source: SourceFile):
    from pddl.parser.problem import ProblemParser

    check_requirements(source)
    return _parse(ProblemParser, source)


def action_offsets(source: SourceFile) -> dict[str, int]:
    """Where each `(:action NAME` starts, by lower-case name."""
    return {m.group(1).lower(): m.start()
            for m in re.finditer(r"\(\s*:action\s+([^\s()]+)", source.code(), re.IGNORECASE)}


def declared_order(source: SourceFile, section: str) -> list[str]:
    """The words of a `(:objects …)` or `(:constants …)` section in file order (type
    names after `-` and the `-` itself left out), lower case."""
    match = re.search(r"\(\s*:" + section + r"\b([^)]*)\)", source.code(), re.IGNORECASE)
    if not match:
        return []
    words = match.group(1).split()
    return [w.lower() for i, w in enumerate(words) if w != "-" and (i == 0 or words[i - 1] != "-")]
