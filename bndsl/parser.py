"""Source text → `ast.Program`, with syntax errors as diagnostics.

The grammar lives in `grammar.lark` (LALR, basic lexer).  A valid file is parsed in one
pass.  When that fails, the file is cut into *declarations* — a new one starts at every
line whose first word is a top-level keyword — and each is parsed on its own, so one
run reports every independent syntax error and keeps every declaration that did parse
(Crafting Interpreters' panic mode, with the declaration keyword as synchronisation
point).  The names those broken declarations would have declared are returned, so the
checker can stay quiet about them instead of cascading "unknown name" errors.
"""

from __future__ import annotations

import re
from functools import lru_cache
from pathlib import Path

from lark import Lark, Token, Transformer, v_args
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken

from bndsl import ast
from bndsl.diagnostics import Diagnostic, DiagnosticSink, Span

TOP_LEVEL_KEYWORDS = (
    "network", "params", "plan", "input", "output", "const", "sensor", "goal", "behavior", "init",
)

#: How each terminal reads in an error message.
TOKEN_DESCRIPTIONS = {
    "NAME": "a name", "INT": "an integer", "NUMBER": "a number",
    "LE": "`<=`", "GE": "`>=`", "EQ": "`==`", "NE": "`!=`", "LT": "`<`", "GT": "`>`",
    "PLUS": "`+`", "MINUS": "`-`", "STAR": "`*`", "SLASH": "`/`",
    "_ASSIGN": "`=`", "_COLON": "`:`", "_COMMA": "`,`", "_SEP": "`;`",
    "_LBRACE": "`{`", "_RBRACE": "`}`", "_LBRACKET": "`[`", "_RBRACKET": "`]`",
    "_LPAR": "`(`", "_RPAR": "`)`", "$END": "end of file",
    **{kw.upper(): f"`{kw}`" for kw in TOP_LEVEL_KEYWORDS + (
        "pre", "add", "del", "do", "if", "then", "else", "and", "or", "not", "true", "false")},
}

_DECLARATION_START = re.compile(r"^[ \t]*(" + "|".join(TOP_LEVEL_KEYWORDS) + r")\b", re.MULTILINE)
_DECLARED_NAME = re.compile(r"^[ \t]*(?:input|output|const|sensor|goal|behavior)[ \t]+([A-Za-z_][A-Za-z0-9_]*)")


@lru_cache(maxsize=1)
def _lark() -> Lark:
    grammar = (Path(__file__).parent / "grammar.lark").read_text()
    return Lark(grammar, parser="lalr", lexer="basic", propagate_positions=True, maybe_placeholders=True)


def _span(line_offset: int, item) -> Span:
    if isinstance(item, Token):
        return Span(item.line + line_offset, item.column, item.end_line + line_offset, item.end_column)
    return Span(item.line + line_offset, item.column, item.end_line + line_offset, item.end_column)


class _Builder(Transformer):
    """Lark parse tree → AST, shifting every span by ``line_offset``."""

    def __init__(self, line_offset: int = 0):
        super().__init__()
        self.offset = line_offset

    def _s(self, item) -> Span:
        return _span(self.offset, item)

    def _name(self, token: Token) -> ast.Name:
        return ast.Name(str(token), self._s(token))

    # expressions
    @v_args(meta=True)
    def number(self, meta, children):
        return ast.Number(float(children[0]), self._s(meta))

    @v_args(meta=True)
    def boolean(self, meta, children):
        return ast.Boolean(children[0].type == "TRUE", self._s(meta))

    def name(self, children):
        return self._name(children[0])

    @v_args(meta=True)
    def index(self, meta, children):
        return ast.Index(self._name(children[0]), children[1], self._s(meta))

    @v_args(meta=True)
    def call(self, meta, children):
        args = tuple(c for c in children[1:] if c is not None)
        return ast.Call(self._name(children[0]), args, self._s(meta))

    @v_args(meta=True)
    def unary(self, meta, children):
        return ast.Unary(str(children[0]), children[1], self._s(meta))

    @v_args(meta=True)
    def binary(self, meta, children):
        return ast.Binary(str(children[1]), children[0], children[2], self._s(meta))

    @v_args(meta=True)
    def if_else(self, meta, children):
        _, cond, _, then, _, otherwise = children
        return ast.IfElse(cond, then, otherwise, self._s(meta))

    # declarations
    def start(self, children):
        return list(children)

    @v_args(meta=True)
    def network_decl(self, meta, children):
        return ast.NetworkDecl(self._name(children[1]), self._s(meta))

    @v_args(meta=True)
    def setting(self, meta, children):
        return ast.Setting(self._name(children[0]), children[1], self._s(meta))

    @v_args(meta=True)
    def params_block(self, meta, children):
        return ast.ParamsBlock(tuple(children[1:]), self._s(meta))

    @v_args(meta=True)
    def plan_block(self, meta, children):
        return ast.PlanBlock(tuple(children[1:]), self._s(meta))

    @v_args(meta=True)
    def input_decl(self, meta, children):
        _, name, dimension, type_name = children
        size, size_span = (None, self._s(meta)) if dimension is None else dimension
        return ast.InputDecl(self._name(name), size, self._name(type_name), self._s(meta), size_span)

    def dimension(self, children):
        return int(children[0]), self._s(children[0])

    @v_args(meta=True)
    def output_decl(self, meta, children):
        _, name, type_name, default = children
        return ast.OutputDecl(self._name(name), self._name(type_name), default, self._s(meta))

    @v_args(meta=True)
    def const_decl(self, meta, children):
        return ast.ConstDecl(self._name(children[1]), children[2], self._s(meta))

    @v_args(meta=True)
    def sensor_decl(self, meta, children):
        return ast.SensorDecl(self._name(children[1]), children[2], self._s(meta))

    @v_args(meta=True)
    def goal_decl(self, meta, children):
        return ast.GoalDecl(self._name(children[1]), children[2], self._s(meta))

    @v_args(meta=True)
    def init_block(self, meta, children):
        return ast.InitBlock(tuple(children[1:]), self._s(meta))

    @v_args(meta=True)
    def init_entry(self, meta, children):
        name, _, count = children
        return ast.InitEntry(self._name(name), 1 if count is None else int(count), self._s(meta))

    @v_args(meta=True)
    def behavior_decl(self, meta, children):
        return ast.BehaviorDecl(self._name(children[1]), tuple(children[2:]), self._s(meta))

    def name_list(self, children):
        return tuple(self._name(t) for t in children)

    def _list_clause(self, kind, meta, children):
        return ast.Clause(kind, names=children[1], span=self._s(meta))

    @v_args(meta=True)
    def pre_clause(self, meta, children):
        return self._list_clause("pre", meta, children)

    @v_args(meta=True)
    def add_clause(self, meta, children):
        return self._list_clause("add", meta, children)

    @v_args(meta=True)
    def del_clause(self, meta, children):
        return self._list_clause("del", meta, children)

    @v_args(meta=True)
    def do_clause(self, meta, children):
        return ast.Clause("do", assignments=tuple(children[1:]), span=self._s(meta))

    @v_args(meta=True)
    def assignment(self, meta, children):
        return ast.Assignment(self._name(children[0]), children[1], self._s(meta))


def _describe(terminals) -> str:
    names = sorted({TOKEN_DESCRIPTIONS.get(t, f"`{t.lower()}`") for t in terminals})
    if len(names) > 6:
        names = names[:6] + ["…"]
    return ", ".join(names)


def _syntax_diagnostic(error: UnexpectedInput, text: str, line_offset: int, sink: DiagnosticSink) -> None:
    if isinstance(error, UnexpectedCharacters):
        char = text[error.pos_in_stream] if error.pos_in_stream < len(text) else ""
        shown = repr(char) if not char.isprintable() or char == "" else f"`{char}`"
        sink.error("BN0002", Span.point(error.line + line_offset, error.column),
                   f"unexpected character {shown}")
        return
    if isinstance(error, UnexpectedToken) and error.token.type != "$END":
        token = error.token
        found = TOKEN_DESCRIPTIONS.get(token.type, "")
        shown = f"`{token}`" if token.type in ("NAME", "INT", "NUMBER") else found
        sink.error("BN0001", _span(line_offset, token), f"unexpected {shown}",
                   hint=f"expected {_describe(error.expected)}")
        return
    expected = getattr(error, "expected", None) or ()
    lines = text.rstrip().splitlines() or [""]
    line = len(lines)
    col = len(lines[-1]) + 1
    sink.error("BN0003", Span.point(line + line_offset, col),
               "unexpected end of declaration" if line_offset or text.strip() else "unexpected end of file",
               hint=f"expected {_describe(expected)}" if expected else None)


def _declarations(source: str) -> list[tuple[int, str]]:
    """Cut ``source`` at lines that start a top-level declaration: ``(line offset, text)``."""
    starts = [m.start() for m in _DECLARATION_START.finditer(source)]
    if not starts or starts[0] != 0:
        starts.insert(0, 0)
    pieces = []
    for begin, end in zip(starts, starts[1:] + [len(source)]):
        pieces.append((source.count("\n", 0, begin), source[begin:end]))
    return pieces


def parse(source: str, filename: str = "<input>") -> tuple[ast.Program, list[Diagnostic]]:
    """Parse ``source``.  Returns the program (every declaration that parsed) and the syntax
    diagnostics; ``program.broken_names`` lists the names of declarations that failed."""
    sink = DiagnosticSink()
    if "\x00" in source:
        sink.error("BN0002", Span.point(source[: source.index("\x00")].count("\n") + 1, 1),
                   "unexpected NUL character (is this a binary file?)")
        return ast.Program(()), sink.items
    try:
        items = _Builder(0).transform(_lark().parse(source))
        return ast.Program(tuple(items)), []
    except UnexpectedInput:
        pass
    items: list = []
    broken: set[str] = set()
    for offset, text in _declarations(source):
        try:
            items.extend(_Builder(offset).transform(_lark().parse(text)))
        except UnexpectedInput as error:
            _syntax_diagnostic(error, text, offset, sink)
            match = _DECLARED_NAME.match(text)
            if match:
                broken.add(match.group(1))
    return ast.Program(tuple(items), frozenset(broken)), sink.items
