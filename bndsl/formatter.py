"""Canonical formatting of `.bn` programs (`bnc fmt`).

Declaration order is kept (it is part of the meaning: ties go to the earlier behavior);
layout, spacing and parentheses are canonical.  Expressions get the fewest parentheses
that re-parse to the same tree, so ``parse(format(x)) == parse(x)``.  Comments survive:
a comment on its own line stays in front of the element that follows it, and a comment
at the end of a line stays at the end of that element's (first) line.

Width.  A line longer than ``width`` (default `DEFAULT_WIDTH`) is wrapped: an expression
breaks before the operators of its loosest chain (``or`` before ``and`` before ``+`` ...)
with the continuation hanging under the chain's first operand, an ``if`` puts ``then``
and ``else`` under its ``if``, a parenthesized part wraps inside its parenthesis, and
name lists and calls break after commas.  Only a single name or number longer than the
line is left to overflow.  The layout depends on the tree and the width alone, so
formatting is idempotent.

Alignment.  A run of declarations of one kind (inputs, outputs, constants, sensors,
goals; the settings of a block; the assignments of a `do`) is aligned in columns: names
padded to the longest, so their ``:`` or ``=`` line up, and their end-of-line comments
start in one column.
"""

from __future__ import annotations

import math
import re

from bndsl import ast
from bndsl.diagnostics import source_lines

INDENT = "    "
DEFAULT_WIDTH = 100
COMMENT_GAP = 2

# binding strength; higher binds tighter
_PRECEDENCE = {"or": 1, "and": 2, "<": 4, "<=": 4, ">": 4, ">=": 4, "==": 4, "!=": 4,
               "+": 5, "-": 5, "*": 6, "/": 6}
_NOT, _NEGATION, _ATOM = 3, 7, 8


def format_number(value: float) -> str:
    if value == int(value) and abs(value) < 1e16:
        return str(int(value))
    return repr(value)


def format_expr(node: ast.Expr, context: int = 0) -> str:
    if isinstance(node, ast.Number):
        if not math.isfinite(node.value):   # an invalid literal (BN0214): keep it as written
            return node.text or repr(node.value)
        return format_number(node.value)
    if isinstance(node, ast.Boolean):
        return "true" if node.value else "false"
    if isinstance(node, ast.Name):
        return node.id
    if isinstance(node, ast.Index):
        return f"{node.base.id}[{format_expr(node.index)}]"
    if isinstance(node, ast.Call):
        return f"{node.func.id}({', '.join(format_expr(a) for a in node.args)})"
    if isinstance(node, ast.Unary):
        if node.op == "-":
            text, strength = "-" + format_expr(node.operand, _NEGATION), _NEGATION
        else:
            text, strength = "not " + format_expr(node.operand, _NOT), _NOT
    elif isinstance(node, ast.Binary):
        strength = _PRECEDENCE[node.op]
        if strength == 4:  # comparisons do not chain
            left, right = format_expr(node.left, 5), format_expr(node.right, 5)
        else:
            left, right = format_expr(node.left, strength), format_expr(node.right, strength + 1)
        text = f"{left} {node.op} {right}"
    elif isinstance(node, ast.IfElse):
        text = f"if {format_expr(node.cond)} then {format_expr(node.then)} else {format_expr(node.otherwise)}"
        strength = 0
    else:  # pragma: no cover - every AST expression class is handled above
        raise TypeError(type(node).__name__)
    return f"({text})" if strength < context else text


def layout_expr(node: ast.Expr, column: int, width: int, context: int = 0) -> list[str]:
    """``node`` laid out from ``column`` within ``width``: the first line's text (which
    starts at ``column``) and the following lines in full, indentation included."""
    flat = format_expr(node, context)
    if column + len(flat) <= width or isinstance(node, (ast.Number, ast.Boolean, ast.Name, ast.Index)):
        return [flat]
    if _strength(node) < context:               # wrapped inside its parentheses
        inner = layout_expr(node, column + 1, width - 1, 0)
        return ["(" + inner[0], *inner[1:-1], inner[-1] + ")"] if len(inner) > 1 else ["(" + inner[0] + ")"]
    pad = " " * column
    if isinstance(node, ast.IfElse):
        lines = _prefixed("if ", node.cond, column, width, "")
        lines += _prefixed("then ", node.then, column, width, pad)
        lines += _prefixed("else ", node.otherwise, column, width, pad)
        return lines
    if isinstance(node, ast.Unary):
        keyword = "-" if node.op == "-" else "not "
        return _prefixed(keyword, node.operand, column, width, "", _NEGATION if node.op == "-" else _NOT)
    if isinstance(node, ast.Call):
        return _listed(f"{node.func.id}(", [a for a in node.args], ")", column, width)
    assert isinstance(node, ast.Binary)
    operands = _chain(node)
    lines = layout_expr(operands[0][1], column, width, operands[0][2])
    for op, operand, strength in operands[1:]:
        current = lines[-1] if len(lines) > 1 else " " * column + lines[-1]
        piece = f" {op} {format_expr(operand, strength)}"
        if len(current) + len(piece) <= width:
            lines[-1] += piece
            continue
        broken = _prefixed(f"{op} ", operand, column, width, pad, strength)
        if _opens_late(operand, strength):       # `2 - 2 * (if ...`: wrap inside the parenthesis
            start = len(current) + len(op) + 2
            inner = layout_expr(operand, start, width, strength)
            if start + len(inner[0]) <= width and len(inner) <= len(broken):
                lines[-1] += f" {op} " + inner[0]
                lines += inner[1:]
                continue
        lines += broken
    return lines


def _opens_late(node: ast.Expr, context: int) -> bool:
    """Does ``node`` wrap inside brackets it opens at its end (a parenthesized part or a
    call last in its chain)?  Then it may start on the current line."""
    if _strength(node) < context or isinstance(node, ast.Call):
        return True
    if isinstance(node, ast.Binary) and _strength(node) >= context:
        _, last, strength = _chain(node)[-1]
        return _opens_late(last, strength)
    return False


def _prefixed(prefix: str, node: ast.Expr, column: int, width: int, pad: str, context: int = 0) -> list[str]:
    """``prefix`` then ``node`` laid out after it; the first line starts with ``pad``."""
    inner = layout_expr(node, column + len(prefix), width, context)
    return [pad + prefix + inner[0], *inner[1:]]


def _listed(opening: str, items: list, closing: str, column: int, width: int) -> list[str]:
    """``opening item, item ... closing``, breaking after commas, continuation under the
    first item."""
    start = column + len(opening)
    pad = " " * start
    lines = [opening]
    for position, item in enumerate(items):
        last = position == len(items) - 1
        tail = closing if last else ","
        text = format_expr(item) if isinstance(item, ast.Expr) else item
        current = lines[-1] if len(lines) > 1 else " " * column + lines[-1]
        gap = "" if current.endswith(opening) and len(lines) == 1 else " "
        if len(current) + len(gap) + len(text) + len(tail) <= width or (len(lines) == 1 and position == 0):
            if isinstance(item, ast.Expr) and len(current) + len(gap) + len(text) + len(tail) > width:
                inner = layout_expr(item, len(current) + len(gap), width - len(tail))
                lines[-1] += gap + inner[0]
                lines += inner[1:]
                lines[-1] += tail
            else:
                lines[-1] += gap + text + tail
        elif isinstance(item, ast.Expr):
            inner = layout_expr(item, start, width - len(tail))
            lines += [pad + inner[0], *inner[1:]]
            lines[-1] += tail
        else:
            lines.append(pad + text + tail)
    return lines


def _strength(node: ast.Expr) -> int:
    if isinstance(node, ast.Binary):
        return _PRECEDENCE[node.op]
    if isinstance(node, ast.Unary):
        return _NEGATION if node.op == "-" else _NOT
    if isinstance(node, ast.IfElse):
        return 0
    return _ATOM


def _chain(node: ast.Binary) -> list[tuple[str | None, ast.Expr, int]]:
    """The operands of ``node``'s left-associated chain of one precedence, each with the
    operator before it and the context it is formatted in (as `format_expr` does)."""
    strength = _PRECEDENCE[node.op]
    if strength == 4:                              # comparisons do not chain
        return [(None, node.left, 5), (node.op, node.right, 5)]
    operands = []
    while isinstance(node, ast.Binary) and _PRECEDENCE[node.op] == strength:
        operands.append((node.op, node.right, strength + 1))
        node = node.left
    operands.append((None, node, strength))
    return operands[::-1]


class _Comments:
    """Comments by line, handed out once each as elements are written."""

    def __init__(self, source: str):
        self.own_line: dict[int, str] = {}
        self.trailing: dict[int, str] = {}
        for number, line in enumerate(source_lines(source), 1):
            match = _comment_in(line)
            if match is None:
                continue
            code, comment = line[:match], line[match:].rstrip()
            (self.trailing if code.strip() else self.own_line)[number] = comment
        self.written_up_to = 0

    def before(self, line: int, indent: str) -> list[str]:
        """Own-line comments between the last element written and ``line``."""
        out = []
        for number in sorted(n for n in self.own_line if self.written_up_to < n < line):
            out.append(indent + self.own_line.pop(number))
        self.written_up_to = max(self.written_up_to, line - 1)
        return out

    def after(self, line: int, end_line: int | None = None) -> str:
        """Trailing comments of ``line`` (through ``end_line`` for an element that spans
        several lines), joined for the element's first formatted line ("" if none)."""
        end_line = line if end_line is None else end_line
        found = [self.trailing.pop(n) for n in range(line, end_line + 1) if n in self.trailing]
        self.written_up_to = max(self.written_up_to, line)
        return "  ".join(found)

    def rest(self) -> list[str]:
        lines = [self.own_line[n] for n in sorted(self.own_line)]
        lines += [self.trailing[n] for n in sorted(self.trailing)]
        self.own_line.clear()
        self.trailing.clear()
        return lines


def _comment_in(line: str) -> int | None:
    index = line.find("#")
    return None if index < 0 else index


_BLOCKS = (ast.ParamsBlock, ast.PlanBlock, ast.BehaviorDecl, ast.InitBlock)
_ALIGNED = (ast.InputDecl, ast.OutputDecl, ast.ConstDecl, ast.SensorDecl, ast.GoalDecl, ast.ResourceDecl)


def format_program(program: ast.Program, source: str = "", width: int = DEFAULT_WIDTH) -> str:
    """The canonical text of ``program`` (``source`` supplies the comments)."""
    writer = _Writer(_Comments(source), width)
    out: list[str] = []
    items = list(program.items)
    index = 0
    previous = None
    while index < len(items):
        item = items[index]
        if previous is not None and (isinstance(item, _BLOCKS) or isinstance(previous, _BLOCKS)
                                     or type(item) is not type(previous)):
            out.append("")
        if isinstance(item, _ALIGNED):
            end = index
            while end < len(items) and type(items[end]) is type(item):
                end += 1
            out.extend(writer.declarations(items[index:end]))
            previous, index = items[end - 1], end
            continue
        out.extend(writer.before(item, ""))
        out.extend(writer.item(item))
        previous, index = item, index + 1
    rest = writer.comments.rest()
    if rest:
        out.append("")
        out.extend(rest)
    text = "\n".join(out).rstrip("\n")
    return re.sub(r"\n{3,}", "\n\n", text) + "\n"


def _effect_text(options: ast.EffectOptions | None) -> str:
    """An add/del entry's ``prob`` and ``degree``, as written after its name."""
    if options is None:
        return ""
    return (f" prob {format_expr(options.prob)}" if options.prob is not None else "") + (
        f" degree {options.degree.id}" if options.degree is not None else "")


class _Writer:
    """Formats items into lines, handing out their comments and aligning groups."""

    def __init__(self, comments: _Comments, width: int):
        self.comments = comments
        self.width = width

    def before(self, node, indent: str) -> list[str]:
        return self.comments.before(node.span.line, indent)

    def expression(self, head: str, node: ast.Expr, indent: str = "", context: int = 0) -> list[str]:
        """``head`` (already holding ``indent``) followed by ``node`` laid out after it."""
        lines = layout_expr(node, len(head), self.width, context)
        return [head + lines[0], *lines[1:]]

    def group(self, entries: list[tuple[object, list[str]]], indent: str, leaf: bool = True) -> list[str]:
        """Lines of aligned entries (node, code lines): each entry's own-line comments in
        front, its trailing comments in one column after the group's first lines."""
        collected = []
        for node, code in entries:
            before = self.comments.before(node.span.line, indent)
            trailing = self.comments.after(node.span.line, node.span.end_line if leaf else None)
            collected.append((before, code, trailing))
        column = max((len(code[0]) for _, code, trailing in collected if trailing), default=0) + COMMENT_GAP
        out: list[str] = []
        for before, code, trailing in collected:
            out.extend(before)
            if trailing:
                code = [code[0].ljust(column) + trailing, *code[1:]]
            out.extend(code)
        return out

    def declarations(self, items: list) -> list[str]:
        """A run of one kind of declaration, aligned."""
        first = items[0]
        if isinstance(first, ast.InputDecl):
            heads = [f"input {i.name.id}" + (f"[{i.size}]" if i.size is not None else "") for i in items]
            wide = max(map(len, heads))
            return self.group([(i, [f"{h.ljust(wide)} : {i.type_name.id}"]) for i, h in zip(items, heads)], "")
        if isinstance(first, ast.OutputDecl):
            wide = max(len(i.name.id) for i in items)
            return self.group([(i, self._with_uses(self.expression(
                f"output {i.name.id.ljust(wide)} : {i.type_name.id} = ", i.default), i.resource)) for i in items], "")
        if isinstance(first, (ast.ConstDecl, ast.ResourceDecl)):
            keyword = "const" if isinstance(first, ast.ConstDecl) else "resource"
            wide = max(len(i.name.id) for i in items)
            return self.group([(i, self.expression(f"{keyword} {i.name.id.ljust(wide)} = ",
                                                   i.value if keyword == "const" else i.units)) for i in items], "")
        if isinstance(first, ast.SensorDecl):
            # names in one column, types (`: truth`) in the next, then the `=`
            names = max((len(i.name.id) for i in items if i.expr is not None), default=0)
            types = max((len(i.type_name.id) + 3 for i in items if i.type_name is not None and i.expr is not None),
                        default=0)
            heads = [i.name.id.ljust(names if i.expr is not None else 0)
                     + (f" : {i.type_name.id}" if i.type_name is not None else "").ljust(types if i.expr is not None else 0)
                     for i in items]
            heads = [h.rstrip() if i.expr is None else h for h, i in zip(heads, items)]
            wide = max((len(h) for h, i in zip(heads, items) if i.expr is not None), default=0)
            return self.group([(i, self.expression(f"sensor {h.ljust(wide)} = ", i.expr)
                                if i.expr is not None else [f"sensor {h}"]) for h, i in zip(heads, items)], "")
        heads = [("not " if i.negated else "") + i.name.id for i in items]
        wide = max((len(h) for h, i in zip(heads, items) if i.expr is not None), default=0)
        return self.group([(i, self._goal_options(self.expression(f"goal {h.ljust(wide)} = ", i.expr)
                            if i.expr is not None else [f"goal {h}"], i)) for h, i in zip(heads, items)], "")

    def _with_uses(self, lines: list[str], resource: ast.Name | None) -> list[str]:
        return lines if resource is None else [*lines[:-1], f"{lines[-1]} uses {resource.id}"]

    def _goal_options(self, lines: list[str], goal: ast.GoalDecl) -> list[str]:
        """A goal's ``permanent``, ``importance`` and ``relevance`` after its expression,
        on its last line."""
        if goal.permanent:
            lines = [*lines[:-1], f"{lines[-1]} permanent"]
        for word, node in (("importance", goal.importance), ("relevance", goal.relevance)):
            if node is not None:
                lines = [*lines[:-1], f"{lines[-1]} {word} {format_expr(node)}"]
        return lines

    def item(self, item) -> list[str]:
        if isinstance(item, ast.NetworkDecl):
            return self.group([(item, [f"network {item.name.id}"])], "")
        if isinstance(item, (ast.ParamsBlock, ast.PlanBlock)):
            keyword = "params" if isinstance(item, ast.ParamsBlock) else "plan"
            lines = self.group([(item, [keyword + " {"])], "", leaf=False)
            wide = max((len(s.name.id) for s in item.settings), default=0)
            lines += self.group([(setting, self.expression(f"{INDENT}{setting.name.id.ljust(wide)} = ", setting.value))
                                 for setting in item.settings], INDENT)
            return lines + self.close(item, "", INDENT)
        if isinstance(item, ast.InitBlock):
            entries = [e.name.id + (f" * {e.count}" if e.count != 1 else "") for e in item.entries]
            one_line = f"init {{ {', '.join(entries)} }}" if entries else "init { }"
            if len(one_line) <= self.width:
                return self.group([(item, [one_line])], "")
            return self.group([(item, ["init {", *(INDENT + e for e in entries), "}"])], "")
        if isinstance(item, ast.BehaviorDecl):
            lines = self.group([(item, [f"behavior {item.name.id} {{"])], "", leaf=False)
            for clause in item.clauses:
                lines += self.clause(clause)
            return lines + self.close(item, "", INDENT)
        raise TypeError(type(item).__name__)  # pragma: no cover

    def clause(self, clause: ast.Clause) -> list[str]:
        if clause.kind == "uses":
            names = [u.name.id + (f" * {format_expr(u.units)}" if u.units is not None else "") for u in clause.uses]
            return self.group([(clause, _listed(f"{INDENT}uses ", names, "", 0, self.width))], INDENT)
        if clause.kind != "do":
            names = [("not " if negated else "") + n.id + _effect_text(o) for n, o, negated in
                     zip(clause.names, clause.options or [None] * len(clause.names),
                         clause.negated or [False] * len(clause.names))]
            return self.group([(clause, _listed(f"{INDENT}{clause.kind} ", names, "", 0, self.width))], INDENT)
        lines = self.group([(clause, [INDENT + "do {"])], INDENT, leaf=False)
        wide = max((len(a.target.id) for a in clause.assignments), default=0)
        lines += self.group([(a, self.expression(f"{INDENT * 2}{a.target.id.ljust(wide)} = ", a.value))
                             for a in clause.assignments], INDENT * 2)
        lines += self.comments.before(clause.span.end_line, INDENT * 2)
        trailing = self.comments.after(clause.span.end_line)
        return lines + [INDENT + "}" + (" " * COMMENT_GAP + trailing if trailing else "")]

    def close(self, node, indent: str, inner: str) -> list[str]:
        """The closing brace of a block, after the comments left inside it."""
        lines = self.comments.before(node.span.end_line, inner)
        trailing = self.comments.after(node.span.end_line)
        return lines + [indent + "}" + (" " * COMMENT_GAP + trailing if trailing else "")]
