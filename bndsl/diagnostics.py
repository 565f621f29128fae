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
    prefix = "".join("\t" if ch == "\t" else " " for ch in source_line[:start])
    return prefix + "^" + "~" * (width - 1)


def source_lines(source: str | None) -> list[str]:
    """The source's lines as the lexer counts them: split at "\n" only (``str.splitlines``
    also splits at form feeds, U+2028 and others, which may sit inside comments)."""
    if source is None:
        return []
    return [line[:-1] if line.endswith("\r") else line for line in source.split("\n")]


def _shown(text: str) -> str:
    """A source line as printed under a diagnostic: control and other non-printable
    characters become `?`, one for one, so the caret line below stays aligned."""
    return "".join(ch if ch == "\t" or ch.isprintable() else "?" for ch in text)


def render(diag: Diagnostic, filename: str, source: str | None, lines: list[str] | None = None) -> str:
    lines = source_lines(source) if lines is None else lines
    out = [f"{filename}:{diag.span.line}:{diag.span.col}: {diag.severity}[{diag.code}]: {diag.message}"]
    if 0 < diag.span.line <= len(lines):
        text = _shown(lines[diag.span.line - 1])
        out.append(f"    {text}")
        out.append(f"    {_underline(text, diag.span)}")
    if diag.secondary is not None:
        out.append(
            f"{filename}:{diag.secondary.line}:{diag.secondary.col}: note: "
            f"{diag.secondary_message or 'related location'}"
        )
        if 0 < diag.secondary.line <= len(lines):
            text = _shown(lines[diag.secondary.line - 1])
            out.append(f"    {text}")
            out.append(f"    {_underline(text, diag.secondary)}")
    if diag.hint:
        out.append(f"    = help: {diag.hint}")
    return "\n".join(out)


def render_all(diags: Iterable[Diagnostic], filename: str, source: str | None) -> str:
    lines = source_lines(source)
    return "\n".join(render(d, filename, source, lines) for d in diags)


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


def did_you_mean(name: str, candidates: Iterable[str]) -> str | None:
    """The closest candidate within a distance that still looks like a typo."""
    best, best_distance = None, None
    limit = max(1, len(name) // 3)
    for candidate in candidates:
        if abs(len(candidate) - len(name)) > limit:
            continue
        distance = edit_distance(name, candidate)
        if distance <= limit and (best_distance is None or distance < best_distance):
            best, best_distance = candidate, distance
    return f"did you mean `{best}`?" if best is not None else None
