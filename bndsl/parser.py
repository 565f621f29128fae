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

import dataclasses
import re
from functools import lru_cache
from pathlib import Path

from lark import Lark, Token, Transformer
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken

from bndsl import ast
from bndsl.diagnostics import Diagnostic, DiagnosticSink, Span, edit_distance, normalized

TOP_LEVEL_KEYWORDS = (
    "network", "params", "plan", "input", "output", "const", "sensor", "goal", "behavior", "init", "resource",
)

#: Every reserved word of the grammar (a name cannot be one of them).
KEYWORDS = TOP_LEVEL_KEYWORDS + (
    "pre", "add", "del", "do", "if", "then", "else", "and", "or", "not", "true", "false", "permanent",
    "uses", "importance", "relevance", "prob", "degree")

#: How each terminal reads in an error message.
TOKEN_DESCRIPTIONS = {
    "NAME": "a name", "INT": "an integer", "NUMBER": "a number",
    "LE": "`<=`", "GE": "`>=`", "EQ": "`==`", "NE": "`!=`", "LT": "`<`", "GT": "`>`",
    "PLUS": "`+`", "MINUS": "`-`", "STAR": "`*`", "SLASH": "`/`",
    "_ASSIGN": "`=`", "_COLON": "`:`", "_COMMA": "`,`", "_SEP": "`;`",
    "_LBRACE": "`{`", "RBRACE": "`}`", "_LBRACKET": "`[`", "_RBRACKET": "`]`",
    "LPAR": "`(`", "RPAR": "`)`", "$END": "end of file",
    **{kw.upper(): f"`{kw}`" for kw in KEYWORDS},
}



@lru_cache(maxsize=1)
def _lark() -> tuple[Lark, "_Builder"]:
    """The parser with the AST builder inlined (LALR calls it while parsing, which skips
    building a parse tree: about twice as fast on large files).  The builder's
    ``offset`` is set before each parse."""
    grammar = (Path(__file__).parent / "grammar.lark").read_text()
    builder = _Builder(0)
    parser = Lark(grammar, parser="lalr", lexer="basic", maybe_placeholders=True, transformer=builder)
    return parser, builder


def _parse_text(text: str, line_offset: int) -> list:
    parser, builder = _lark()
    builder.offset = line_offset
    builder.extents = {}
    try:
        return parser.parse(text)
    finally:
        builder.extents = {}


def _integer(token: Token) -> int:
    """An integer literal's value; one of more than 18 digits stands for 10**18, beyond
    every bound the checker applies (Python refuses to convert numbers of thousands of
    digits, and none is meaningful here)."""
    digits = str(token).lstrip("0") or "0"
    return int(digits) if len(digits) <= 18 else 10**18


class _Builder(Transformer):
    """Lark callbacks → AST nodes, shifting every span by ``offset`` lines.

    Runs inline in the LALR parser (no parse tree is built), where lark offers no
    ``Meta``; a node's span is computed from its first and last child instead.
    """

    def __init__(self, offset: int = 0):
        super().__init__()
        self.offset = offset
        self.extents: dict[int, Span] = {}   # id(node) -> span including its parentheses

    def _s(self, *children) -> Span:
        """The span from the first to the last present child (a token, a node or a tuple)."""
        first = last = None
        for child in children:
            if child is None or (type(child) is tuple and not child):
                continue
            if first is None:
                first = child[0] if type(child) is tuple else child
            last = child[-1] if type(child) is tuple else child
        offset, extents = self.offset, self.extents
        if type(first) is Token:
            line, col = first.line + offset, first.column
        else:
            span = extents.get(id(first), first.span) if extents else first.span
            line, col = span.line, span.col
        if type(last) is Token:
            return Span(line, col, last.end_line + offset, last.end_column)
        span = extents.get(id(last), last.span) if extents else last.span
        return Span(line, col, span.end_line, span.end_col)

    def _name(self, token: Token) -> ast.Name:
        offset = self.offset
        return ast.Name(str(token), Span(token.line + offset, token.column, token.end_line + offset, token.end_column))

    # expressions
    def number(self, children):
        return ast.Number(float(children[0]), self._s(*children), text=str(children[0]))

    def boolean(self, children):
        return ast.Boolean(children[0].type == "TRUE", self._s(*children))

    def name(self, children):
        return self._name(children[0])

    def index(self, children):
        # the closing bracket is filtered out: extend the span by one column for it
        span = self._s(*children)
        return ast.Index(self._name(children[0]), children[1], Span(span.line, span.col, span.end_line, span.end_col + 1))

    def call(self, children):
        args = tuple(c for c in children[2:-1] if c is not None)
        return ast.Call(self._name(children[0]), args, self._s(*children))

    def parenthesized(self, children):
        """Parentheses make no node and leave the expression's own span alone (a name in
        parentheses is still reported at the name), but the span of an *enclosing*
        expression reaches out to them: ``extents`` remembers them for `_s`."""
        inner = children[1]
        self.extents[id(inner)] = self._s(*children)
        return inner

    def unary(self, children):
        return ast.Unary(str(children[0]), children[1], self._s(*children))

    def binary(self, children):
        return ast.Binary(str(children[1]), children[0], children[2], self._s(*children))

    def if_else(self, children):
        _, cond, _, then, _, otherwise = children
        return ast.IfElse(cond, then, otherwise, self._s(*children))

    # declarations
    def start(self, children):
        return list(children)

    def network_decl(self, children):
        return ast.NetworkDecl(self._name(children[1]), self._s(*children))

    def setting(self, children):
        return ast.Setting(self._name(children[0]), children[1], self._s(*children))

    def params_block(self, children):
        return ast.ParamsBlock(tuple(children[1:-1]), self._s(*children))

    def plan_block(self, children):
        return ast.PlanBlock(tuple(children[1:-1]), self._s(*children))

    def input_decl(self, children):
        _, name, dimension, type_name = children
        size, size_span = (None, self._s(name)) if dimension is None else dimension
        return ast.InputDecl(self._name(name), size, self._name(type_name), self._s(*children), size_span)

    def dimension(self, children):
        return _integer(children[0]), self._s(children[0])

    def output_decl(self, children):
        _, name, type_name, default, _uses, resource = children
        return ast.OutputDecl(self._name(name), self._name(type_name), default, self._s(*children),
                              None if resource is None else self._name(resource))

    def const_decl(self, children):
        return ast.ConstDecl(self._name(children[1]), children[2], self._s(*children))

    def sensor_decl(self, children):
        _, name, type_name, expr = children
        return ast.SensorDecl(self._name(name), expr, self._s(*children),
                              None if type_name is None else self._name(type_name))

    def goal_decl(self, children):
        _, negated, name, expr, permanent, _importance, importance, _relevance, relevance = children
        return ast.GoalDecl(self._name(name), expr, self._s(*children), permanent is not None, importance, relevance,
                            negated=negated is not None)

    def resource_decl(self, children):
        return ast.ResourceDecl(self._name(children[1]), children[2], self._s(*children))

    def init_block(self, children):
        return ast.InitBlock(tuple(children[1:-1]), self._s(*children))

    def init_entry(self, children):
        name, _, count = children
        return ast.InitEntry(self._name(name), 1 if count is None else _integer(count), self._s(*children))

    def behavior_decl(self, children):
        return ast.BehaviorDecl(self._name(children[1]), tuple(children[2:-1]), self._s(*children))

    def condition(self, children):
        """(names, negated flags, the last token) of a ``pre`` list."""
        negated = tuple(flag for flag, _ in children)
        return tuple(name for _, name in children), negated if any(negated) else (), children[-1][1]

    def literal(self, children):
        negation, name = children
        return negation is not None, self._name(name)

    def pre_clause(self, children):
        names, negated, _last = children[1]
        return ast.Clause("pre", names=names, span=self._s(children[0], *names), negated=negated)

    def add_clause(self, children):
        return self._effect_clause("add", children)

    def del_clause(self, children):
        return self._effect_clause("del", children)

    def _effect_clause(self, kind: str, children) -> ast.Clause:
        names, options, last = children[1]
        return ast.Clause(kind, names=names, span=self._s(children[0], last), options=options)

    def effect_list(self, children):
        """(names, options, the last token or node) of an add/del list."""
        options = tuple(c[1] for c in children)
        return tuple(c[0] for c in children), options if any(options) else (), children[-1][2]

    def effect(self, children):
        name, _prob, prob, _degree, degree = children
        options = None if prob is None and degree is None else ast.EffectOptions(
            prob, None if degree is None else self._name(degree))
        last = degree if degree is not None else prob if prob is not None else name
        return self._name(name), options, last

    def uses_clause(self, children):
        uses = tuple(children[1:])
        return ast.Clause("uses", span=self._s(children[0], uses[-1]), uses=uses)

    def use_entry(self, children):
        name, _star, units = children
        return ast.Use(self._name(name), units, self._s(*children))

    def do_clause(self, children):
        return ast.Clause("do", assignments=tuple(children[1:-1]), span=self._s(*children))

    def assignment(self, children):
        return ast.Assignment(self._name(children[0]), children[1], self._s(*children))



_EXPRESSION_START = {"NAME", "NUMBER", "INT", "TRUE", "FALSE", "LPAR", "MINUS", "NOT", "IF"}


def _describe(terminals) -> str:
    terminals = set(terminals)
    prefix = []
    if _EXPRESSION_START <= terminals:
        terminals -= _EXPRESSION_START
        prefix = ["an expression"]
    names = prefix + sorted({TOKEN_DESCRIPTIONS.get(t, f"`{t.lower()}`") for t in terminals})
    if len(names) > 6:
        names = names[:6] + ["…"]
    return ", ".join(names)


def _syntax_diagnostic(error: UnexpectedInput, text: str, line_offset: int, sink: DiagnosticSink) -> None:
    if isinstance(error, UnexpectedCharacters):
        char = text[error.pos_in_stream] if error.pos_in_stream < len(text) else ""
        shown = repr(char) if not char.isprintable() or char == "" else f"`{char}`"
        sink.error("BN0002", Span.point(error.line + line_offset, error.column),
                   f"unexpected character {shown}",
                   hint="is this a binary file?" if char == "\x00" else None)
        return
    if isinstance(error, UnexpectedToken) and error.token.type != "$END":
        token = error.token
        found = TOKEN_DESCRIPTIONS.get(token.type, "")
        shown = f"`{token}`" if token.type in ("NAME", "INT", "NUMBER") else found
        keyword = misspelt_keyword(str(token)) if token.type == "NAME" else None
        hint = f"did you mean `{keyword}`?" if keyword else f"expected {_describe(error.expected)}"
        sink.error("BN0001", Span(token.line + line_offset, token.column, token.end_line + line_offset,
                                  token.end_column), f"unexpected {shown}", hint=hint)
        return
    expected = getattr(error, "expected", None) or ()
    line, col = _end_of_last_token(text)
    sink.error("BN0003", Span.point(line + line_offset, col),
               "unexpected end of declaration" if line_offset or text.strip() else "unexpected end of file",
               hint=f"expected {_describe(expected)}" if expected else None)


def _end_of_last_token(text: str) -> tuple[int, int]:
    """Where the last real token of ``text`` ends: comments and blank lines are skipped.
    (No string literals exist, so every ``#`` starts a comment.)"""
    lines = text.split("\n")
    for number in range(len(lines), 0, -1):
        code = lines[number - 1].split("#", 1)[0].rstrip()
        if code:
            return number, len(code) + 1
    return 1, 1


_STRAY = r"[^A-Za-z0-9_\n=<>!+\-*/:,;{}\[\]()#.]"
"""A character that separates words without being part of the language: blanks, and the
control or non-ASCII characters the lexer rejects (BN0002), which must not hide the words
around them from recovery."""
_NAME = r"[A-Za-z_][A-Za-z0-9_]*"
_LEADING_WORDS = re.compile(rf"{_STRAY}*({_NAME})(?:{_STRAY}+({_NAME}))?")
_MORE_NAMES = re.compile(rf"{_STRAY}*,{_STRAY}*({_NAME})")


def _listed_after(line: str, end: int) -> list[str]:
    """The names of a comma list that continues at ``end`` (``sensor a, b``)."""
    names = []
    while match := _MORE_NAMES.match(line, end):
        names.append(match.group(1))
        end = match.end()
    return names


def misspelt_keyword(word: str) -> str | None:
    """The top-level keyword ``word`` looks like a typo of (``Sensor``, ``behaviour``), if any."""
    if word in TOP_LEVEL_KEYWORDS or len(word) < 3:
        return None
    lowered = word.lower()
    for keyword in TOP_LEVEL_KEYWORDS:
        allowed = 2 if len(keyword) >= 5 and len(word) >= 4 else 1
        if lowered == keyword or edit_distance(lowered, keyword) <= allowed:
            return keyword
    return None


def _declared(line: str) -> tuple[bool, frozenset[str]]:
    """Whether ``line`` starts a declaration, and the names it seems to declare.

    A declaration starts with a top-level keyword, or with a word that looks like a
    misspelt one followed by a name (``Sensor far = …``; elsewhere a line never starts with
    two names).  It declares the name after the keyword and any names listed after that
    one with commas (``sensor a, b`` is a syntax error that still names both).
    """
    match = _LEADING_WORDS.match(line)
    if not match:
        return False, frozenset()
    first, second = match.group(1), match.group(2)
    keyword = first if first in TOP_LEVEL_KEYWORDS else (misspelt_keyword(first) if second is not None else None)
    if keyword is None:
        return False, frozenset()
    if keyword == "network":
        return True, frozenset({ast.BROKEN_NETWORK})
    if keyword == "params":
        return True, frozenset({ast.BROKEN_PARAMS})
    if second is None:
        return True, frozenset()
    return True, frozenset([second, *_listed_after(line, match.end())])


def _declarations(source: str) -> list[tuple[int, str, frozenset[str]]]:
    """Cut ``source`` where a top-level declaration starts (`_declared`):
    ``(line offset, text, names the piece declares)``."""
    pieces: list[tuple[int, str, frozenset[str]]] = []
    current: list[str] = []
    start = 0
    names: frozenset[str] = frozenset()
    for number, line in enumerate(source.split("\n")):
        starts, declared = _declared(line)
        if starts and current:
            pieces.append((start, "\n".join(current), names))
            current, start = [], number
        if starts or not pieces and not current:
            names = declared
        current.append(line)
    pieces.append((start, "\n".join(current), names))
    return pieces


MAX_NESTING = 200
"""Deepest expression accepted (BN0216).  Every later stage walks expressions
recursively; a bound here keeps them all far from Python's recursion limit."""


def _expressions(item) -> list:
    if isinstance(item, (ast.ParamsBlock, ast.PlanBlock)):
        return [s.value for s in item.settings]
    if isinstance(item, ast.OutputDecl):
        return [item.default]
    if isinstance(item, ast.ConstDecl):
        return [item.value]
    if isinstance(item, ast.SensorDecl):
        return [item.expr] if item.expr is not None else []
    if isinstance(item, ast.GoalDecl):
        return [e for e in (item.expr, item.importance, item.relevance) if e is not None]
    if isinstance(item, ast.ResourceDecl):
        return [item.units]
    if isinstance(item, ast.BehaviorDecl):
        return [a.value for c in item.clauses for a in c.assignments] + [
            o.prob for c in item.clauses for o in c.options if o is not None and o.prob is not None] + [
            u.units for c in item.clauses for u in c.uses if u.units is not None]
    return []


def _children(node) -> tuple:
    if isinstance(node, ast.Binary):
        return node.left, node.right
    if isinstance(node, ast.Unary):
        return (node.operand,)
    if isinstance(node, ast.IfElse):
        return node.cond, node.then, node.otherwise
    if isinstance(node, ast.Call):
        return node.args
    if isinstance(node, ast.Index):
        return (node.index,)
    return ()


def nesting_depth(expr) -> int:
    """The depth of an expression tree, without recursion."""
    deepest = 0
    stack = [(expr, 1)]
    while stack:
        node, depth = stack.pop()
        deepest = max(deepest, depth)
        stack.extend((child, depth + 1) for child in _children(node))
    return deepest


def _limit_nesting(items: list, sink: DiagnosticSink, broken: set[str]) -> list:
    kept = []
    for item in items:
        too_deep = [(e, d) for e in _expressions(item) if (d := nesting_depth(e)) > MAX_NESTING]
        if not too_deep:
            kept.append(item)
            continue
        for expr, depth in too_deep:
            sink.error("BN0216", expr.span,
                       f"expression nested too deeply ({depth} levels; at most {MAX_NESTING})",
                       hint="name parts of it as sensors or constants, or reduce an array with sum/min/max/any/all")
        name = getattr(item, "name", None)
        if isinstance(name, ast.Name):
            broken.add(name.id)
    return kept


def _split_at_failing_line(error: UnexpectedInput, text: str, offset: int):
    """When a piece fails at the first token of a later line and the lines before it parse
    on their own, keep those and make the failing line start a piece of its own.  This is
    what stops a line with a misspelt or missing keyword (``gaol g = …``, ``Params {``,
    ``distance : real``) from taking the valid declaration above it down with it."""
    line = getattr(error, "line", None)
    if not isinstance(line, int) or line <= 1:
        return None
    lines = text.split("\n")
    before = "\n".join(lines[: line - 1])
    if lines[line - 1][: error.column - 1].strip():
        return None  # the failing token is not the first on its line
    try:
        parsed = _parse_text(before, offset)
    except UnexpectedInput:
        return None
    rest = "\n".join(lines[line - 1:])
    return parsed, (offset + line - 1, rest, _declared_by_line(lines[line - 1]))


def _declared_by_line(line: str) -> frozenset[str]:
    """The names a (broken) declaration line seems to declare: those of `_declared`, else
    the line's first word (a declaration whose keyword is missing)."""
    starts, names = _declared(line)
    if starts:
        return names
    match = _LEADING_WORDS.match(line)
    if match and misspelt_keyword(match.group(1)) == "params":     # `Params {`: its rule is unknown
        return frozenset({match.group(1), ast.BROKEN_PARAMS})
    return frozenset({match.group(1)}) if match else frozenset()


def parse(source: str, filename: str = "<input>") -> tuple[ast.Program, list[Diagnostic]]:
    """Parse ``source``.  Returns the program (every declaration that parsed) and the syntax
    diagnostics; ``program.broken_names`` lists the names of declarations that failed."""
    sink = DiagnosticSink()
    source = normalized(source)
    try:
        items = _parse_text(source, 0)
    except UnexpectedInput:
        pass
    else:
        broken: set[str] = set()
        items = _limit_nesting(items, sink, broken)
        return ast.Program(tuple(items), frozenset(broken), complete=not sink.items), sink.items
    items: list = []
    broken: set[str] = set()
    pending = list(reversed(_declarations(source)))
    while pending:
        offset, text, names = pending.pop()
        try:
            items.extend(_parse_text(text, offset))
        except UnexpectedInput as error:
            split = _split_at_failing_line(error, text, offset)
            if split is not None:
                parsed, rest = split
                items.extend(parsed)
                pending.append(rest)
                continue
            _syntax_diagnostic(error, text, offset, sink)
            broken.update(names)
    items = _limit_nesting(items, sink, broken)
    return ast.Program(tuple(items), frozenset(broken), complete=False), sink.items
