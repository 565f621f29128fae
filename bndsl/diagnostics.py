"""One `Diagnostic` type for every stage, collected rather than raised.

Parsing and checking append to a `DiagnosticSink`; the CLI renders the collected list
gcc-style (``FILE:LINE:COL: error[BN0104]: message``, the source line, a caret
underline, then notes and hints) or as JSON for editors.  Codes are stable and each is
documented in `spec/diagnostics.md`.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Iterable

ERROR = "error"
WARNING = "warning"


@dataclass(frozen=True)
class Span:
    """A source range, 1-based lines and columns, ``end_col`` exclusive."""

    line: int
    col: int
    end_line: int
    end_col: int

    @staticmethod
    def point(line: int, col: int, width: int = 1) -> "Span":
        return Span(line, col, line, col + max(width, 1))


NO_SPAN = Span(1, 1, 1, 2)


@dataclass(frozen=True)
class Diagnostic:
    code: str
    severity: str
    span: Span
    message: str
    hint: str | None = None
    secondary: Span | None = None
    secondary_message: str | None = None

    @property
    def is_error(self) -> bool:
        return self.severity == ERROR

    def to_json(self, filename: str) -> dict:
        data = {
            "file": filename,
            "line": self.span.line,
            "col": self.span.col,
            "end_line": self.span.end_line,
            "end_col": self.span.end_col,
            "severity": self.severity,
            "code": self.code,
            "message": self.message,
        }
        if self.hint:
            data["hint"] = self.hint
        if self.secondary:
            data["secondary"] = {
                "line": self.secondary.line,
                "col": self.secondary.col,
                "message": self.secondary_message or "",
            }
        return data


@dataclass
class DiagnosticSink:
    """Collects diagnostics; stages report and carry on."""

    items: list[Diagnostic] = field(default_factory=list)

    def error(self, code: str, span: Span, message: str, **extra) -> None:
        self.items.append(Diagnostic(code, ERROR, span, message, **extra))

    def warning(self, code: str, span: Span, message: str, **extra) -> None:
        self.items.append(Diagnostic(code, WARNING, span, message, **extra))

    @property
    def has_errors(self) -> bool:
        return any(d.is_error for d in self.items)

    def sorted(self) -> list[Diagnostic]:
        return sorted(self.items, key=lambda d: (d.span.line, d.span.col, d.severity != ERROR))


class CheckFailed(Exception):
    """Raised by the convenience loaders when a program has errors."""

    def __init__(self, filename: str, source: str, diagnostics: list[Diagnostic]):
        self.filename = filename
        self.source = source
        self.diagnostics = diagnostics
        super().__init__(render_all(diagnostics, filename, source))


def _underline(source_line: str, span: Span) -> str:
    start = max(span.col - 1, 0)
    if span.end_line == span.line:
        width = max(span.end_col - span.col, 1)
    else:
        width = max(len(source_line) - start, 1)
    width = min(width, max(len(source_line) - start, 1))
    prefix = "".join("\t" if ch == "\t" else " " for ch in source_line[:start])
    return prefix + "^" + "~" * (width - 1)


SHOWN_LINE = 120
"""Longest source line echoed under a diagnostic; a longer one is cut around the caret."""

SHOWN_CONTEXT = 40
"""Characters kept before the caret when a line is cut."""

MAX_SHOWN = 50
"""Diagnostics printed per file unless asked otherwise (`bnc check --max-errors`)."""


def _window(text: str, span: Span) -> tuple[str, Span]:
    """``text`` cut to at most `SHOWN_LINE` characters from a little before ``span``'s
    start, with ``…`` where it was cut, and the span moved to match."""
    if len(text) <= SHOWN_LINE:
        return text, span
    start = max(span.col - 1 - SHOWN_CONTEXT, 0)
    end = min(start + SHOWN_LINE, len(text))
    head = "…" if start > 0 else ""
    tail = "…" if end < len(text) else ""
    shift = start - len(head)
    col = span.col - shift
    end_col = span.end_col - shift if span.end_line == span.line else end - shift + 1
    end_col = max(min(end_col, end - shift + 1), col + 1)
    return head + text[start:end] + tail, Span(span.line, col, span.line, end_col)


def _echo(lines: list[str], span: Span) -> list[str]:
    """The source line of ``span`` and its caret line, or nothing when out of range."""
    if not 0 < span.line <= len(lines):
        return []
    text, span = _window(_shown(lines[span.line - 1]), span)
    return [f"    {text}", f"    {_underline(text, span)}"]


def normalized(source: str) -> str:
    """The text as the front end reads it: a leading byte-order mark dropped, and in a
    file whose lines all end in a lone ``\\r`` (no ``\\n`` anywhere: old Mac files) each
    ``\\r`` made a ``\\n``.  Elsewhere ``\\r`` is a blank, so ``\\r\\n`` ends one line
    and a stray ``\\r`` in a comment ends none."""
    if source.startswith("\ufeff"):
        source = source[1:]
    if "\r" in source and "\n" not in source:
        source = source.replace("\r", "\n")
    return source


def source_lines(source: str | None) -> list[str]:
    """The source's lines as the lexer counts them: `normalized`, split at "\\n" only
    (``str.splitlines`` also splits at form feeds, U+2028 and others, which may sit inside
    comments), without the ``\\r`` of a ``\\r\\n``."""
    if source is None:
        return []
    return [line[:-1] if line.endswith("\r") else line for line in normalized(source).split("\n")]


def _shown(text: str) -> str:
    """A source line as printed under a diagnostic: control and other non-printable
    characters become `?`, one for one, so the caret line below stays aligned."""
    return "".join(ch if ch == "\t" or ch.isprintable() else "?" for ch in text)


def render(diag: Diagnostic, filename: str, source: str | None, lines: list[str] | None = None) -> str:
    lines = source_lines(source) if lines is None else lines
    out = [f"{filename}:{diag.span.line}:{diag.span.col}: {diag.severity}[{diag.code}]: {diag.message}"]
    out += _echo(lines, diag.span)
    if diag.secondary is not None:
        out.append(
            f"{filename}:{diag.secondary.line}:{diag.secondary.col}: note: "
            f"{diag.secondary_message or 'related location'}"
        )
        out += _echo(lines, diag.secondary)
    if diag.hint:
        out.append(f"    = help: {diag.hint}")
    return "\n".join(out)


def render_all(diags: Iterable[Diagnostic], filename: str, source: str | None, limit: int | None = MAX_SHOWN) -> str:
    """Every diagnostic rendered, or the first ``limit`` (0 or None: all) and one line
    saying how many more there are."""
    diags = list(diags)
    lines = source_lines(source)
    shown = diags[:limit] if limit else diags
    out = [render(d, filename, source, lines) for d in shown]
    if len(shown) < len(diags):
        more = len(diags) - len(shown)
        out.append(f"{filename}: {more:,} more diagnostic{'s' if more != 1 else ''} not shown "
                   f"(`bnc check --max-errors 0` shows all)")
    return "\n".join(out)


def to_json(diags: Iterable[Diagnostic], filename: str) -> str:
    return json.dumps([d.to_json(filename) for d in diags], indent=2)


def edit_distance(a: str, b: str) -> int:
    """Optimal-string-alignment distance (Levenshtein plus adjacent transpositions, the
    commonest typo: `fra` for `far` is 1), for "did you mean" hints."""
    rows = [list(range(len(b) + 1))]
    for i, ca in enumerate(a, 1):
        row = [i]
        for j, cb in enumerate(b, 1):
            cost = min(rows[-1][j] + 1, row[j - 1] + 1, rows[-1][j - 1] + (ca != cb))
            if i > 1 and j > 1 and ca == b[j - 2] and a[i - 2] == cb:
                cost = min(cost, rows[-2][j - 2] + 1)
            row.append(cost)
        rows.append(row)
    return rows[-1][-1]


class NameIndex:
    """Candidate names indexed for "did you mean".

    Each candidate is filed under itself and every string it becomes with one character
    deleted; a misspelt name looks up the same strings of its own.  Two names that share
    one differ by at most one insertion and one deletion, which covers one edit of any
    kind (insertion, deletion, substitution, adjacent transposition), the typos a hint is
    for, without comparing the name with every candidate: thousands of unknown names
    among thousands of declared ones would otherwise cost millions of comparisons.  When
    nothing shares a string, a small list is still searched whole for a farther match,
    within a fixed budget of comparisons per list.
    """

    SEARCHED_WHOLE = 256          # lists at most this long are searched whole on a miss
    BUDGET = 20_000               # comparisons such searches may make per list

    def __init__(self, candidates: Iterable[str]):
        self.order: dict[str, int] = {}
        self.keys: dict[str, list[str]] = {}
        self.budget = self.BUDGET
        for candidate in candidates:
            if candidate in self.order or len(candidate) > 2 * SHOWN_LINE:
                continue
            self.order[candidate] = len(self.order)
            for key in _deletions(candidate):
                self.keys.setdefault(key, []).append(candidate)

    def near(self, name: str) -> list[str]:
        """The candidates worth comparing with ``name``, in the order they were given."""
        found: set[str] = set()
        for key in _deletions(name):
            found.update(self.keys.get(key, ()))
        if not found and len(self.order) <= self.SEARCHED_WHOLE and self.budget >= len(self.order):
            self.budget -= len(self.order)
            return list(self.order)
        return sorted(found, key=self.order.__getitem__)


def _deletions(word: str) -> set[str]:
    """``word`` and every string it becomes with one character deleted."""
    return {word, *(word[:i] + word[i + 1:] for i in range(len(word)))}


def did_you_mean(name: str, candidates: Iterable[str] | NameIndex) -> str | None:
    """The closest candidate within a distance that still looks like a typo (one edit per
    three characters); of equally close ones, the first."""
    if len(name) > 2 * SHOWN_LINE:
        return None
    index = candidates if isinstance(candidates, NameIndex) else NameIndex(candidates)
    limit = max(1, len(name) // 3)
    best, best_distance = None, None
    for candidate in index.near(name):
        if abs(len(candidate) - len(name)) > limit:
            continue
        distance = edit_distance(name, candidate)
        if distance <= limit and (best_distance is None or distance < best_distance):
            best, best_distance = candidate, distance
    return f"did you mean `{best}`?" if best is not None else None
