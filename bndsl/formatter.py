"""Canonical formatting of `.bn` programs (`bnc fmt`).

Declaration order is kept (it is part of the meaning: ties go to the earlier behavior);
layout, spacing and parentheses are canonical.  Expressions get the fewest parentheses
that re-parse to the same tree, so ``parse(format(x)) == parse(x)``.  Comments survive:
a comment on its own line stays in front of the element that follows it, and a comment
at the end of a line stays at the end of that element's line.
"""

from __future__ import annotations

import math
import re

from bndsl import ast
from bndsl.diagnostics import source_lines

INDENT = "    "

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
        several lines), joined onto the element's one formatted line."""
        end_line = line if end_line is None else end_line
        found = [self.trailing.pop(n) for n in range(line, end_line + 1) if n in self.trailing]
        self.written_up_to = max(self.written_up_to, line)
        return "".join(f"  {c}" for c in found)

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


def format_program(program: ast.Program, source: str = "") -> str:
    comments = _Comments(source)
    out: list[str] = []
    previous = None
    for item in program.items:
        if previous is not None and (isinstance(item, _BLOCKS) or isinstance(previous, _BLOCKS)
                                     or type(item) is not type(previous)):
            out.append("")
        out.extend(comments.before(item.span.line, ""))
        out.extend(_format_item(item, comments))
        previous = item
    rest = comments.rest()
    if rest:
        out.append("")
        out.extend(rest)
    text = "\n".join(out).rstrip("\n")
    return re.sub(r"\n{3,}", "\n\n", text) + "\n"


def _line(text: str, node, comments: _Comments, indent: str = "", leaf: bool = True) -> list[str]:
    """``text`` on one line with the comments that belong to ``node``.  A leaf element
    (everything but a block's opening line) takes the trailing comments of every line it spans."""
    lines = comments.before(node.span.line, indent)
    end_line = node.span.end_line if leaf else None
    return lines + [indent + text + comments.after(node.span.line, end_line)]


def _format_item(item, comments: _Comments) -> list[str]:
    if isinstance(item, ast.NetworkDecl):
        return _line(f"network {item.name.id}", item, comments)
    if isinstance(item, (ast.ParamsBlock, ast.PlanBlock)):
        keyword = "params" if isinstance(item, ast.ParamsBlock) else "plan"
        lines = _line(keyword + " {", item, comments, leaf=False)
        width = max((len(s.name.id) for s in item.settings), default=0)
        for setting in item.settings:
            text = f"{setting.name.id.ljust(width)} = {format_expr(setting.value)}"
            lines += _line(text, setting, comments, INDENT)
        lines += comments.before(item.span.end_line, INDENT) + ["}" + comments.after(item.span.end_line)]
        return lines
    if isinstance(item, ast.InputDecl):
        size = f"[{item.size}]" if item.size is not None else ""
        return _line(f"input {item.name.id}{size} : {item.type_name.id}", item, comments)
    if isinstance(item, ast.OutputDecl):
        return _line(f"output {item.name.id} : {item.type_name.id} = {format_expr(item.default)}", item, comments)
    if isinstance(item, ast.ConstDecl):
        return _line(f"const {item.name.id} = {format_expr(item.value)}", item, comments)
    if isinstance(item, (ast.SensorDecl, ast.GoalDecl)):
        keyword = "sensor" if isinstance(item, ast.SensorDecl) else "goal"
        value = f" = {format_expr(item.expr)}" if item.expr is not None else ""
        return _line(f"{keyword} {item.name.id}{value}", item, comments)
    if isinstance(item, ast.InitBlock):
        entries = ", ".join(e.name.id + (f" * {e.count}" if e.count != 1 else "") for e in item.entries)
        return _line(f"init {{ {entries} }}" if entries else "init { }", item, comments)
    if isinstance(item, ast.BehaviorDecl):
        lines = _line(f"behavior {item.name.id} {{", item, comments, leaf=False)
        for clause in item.clauses:
            if clause.kind == "do":
                lines += _line("do {", clause, comments, INDENT, leaf=False)
                for assignment in clause.assignments:
                    text = f"{assignment.target.id} = {format_expr(assignment.value)}"
                    lines += _line(text, assignment, comments, INDENT * 2)
                lines += comments.before(clause.span.end_line, INDENT * 2)
                lines.append(INDENT + "}" + comments.after(clause.span.end_line))
            else:
                lines += _line(f"{clause.kind} {', '.join(n.id for n in clause.names)}", clause, comments, INDENT)
        lines += comments.before(item.span.end_line, INDENT) + ["}" + comments.after(item.span.end_line)]
        return lines
    raise TypeError(type(item).__name__)  # pragma: no cover
