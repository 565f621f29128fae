"""Type checking and constant folding of expressions: `ast.Expr` → typed `ir.Expr`.

One `ExpressionChecker` per program holds the symbol table.  A sub-expression with an
error is reported once and becomes ``None`` (a poison value), and every enclosing
expression that meets ``None`` stays quiet, so one mistake gives one diagnostic.
Constants are folded with the same IEEE-754 rules as the runtime (`fold_binary`), so
``battery_max / 2`` is a number in the IR and ``x / 0`` is reported here.  A folded
constant is always finite (BN0214 otherwise): no engine, code generator or setting ever
meets an infinity or a NaN written in the program.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

from bndsl import ast, ir
from bndsl.diagnostics import DiagnosticSink, NameIndex, did_you_mean

#: Symbol kinds as they read in messages.
KIND_WORDS = {
    "input": "an input", "output": "an output", "const": "a constant", "sensor": "a sensor",
    "goal": "a goal", "behavior": "a behavior", "network": "the network", "resource": "a resource",
}


@dataclass(frozen=True)
class Symbol:
    kind: str
    index: int
    decl: object           # the declaring AST node (for "first declared here")
    type: ir.ValueType | None = None
    value: float | bool | None = None   # consts only


def ieee_divide(a: float, b: float) -> float:
    """IEEE-754 division, as C computes it: no exception for a zero divisor."""
    if b != 0.0:
        return a / b
    if a != a or a == 0.0:
        return math.nan
    return math.copysign(math.inf, a) * math.copysign(1.0, b)


def fold_binary(op: str, a, b):
    if op == "+":
        return a + b
    if op == "-":
        return a - b
    if op == "*":
        return a * b
    if op == "/":
        return ieee_divide(a, b)
    if op == "<":
        return a < b
    if op == "<=":
        return a <= b
    if op == ">":
        return a > b
    if op == ">=":
        return a >= b
    if op == "==":
        return a == b
    if op == "!=":
        return a != b
    if op == "and":
        return a and b
    if op == "or":
        return a or b
    raise ValueError(op)


HELPERS = ("ramp", "threshold")
"""Activator helpers RHBP users know, written out into builtins by the checker (no new IR):
``ramp(x, zero, full)`` = min(max((x − zero) / (full − zero), 0), 1), the linear
activator (0 at ``zero``, 1 at ``full``, either direction); ``threshold(x, t)`` = 1 when
x >= t, else 0."""

FUNCTIONS = ir.BUILTINS + HELPERS


def _real(x) -> ir.Const:
    return ir.Const(float(x), ir.REAL_T)


def _bool(x) -> ir.Const:
    return ir.Const(bool(x), ir.BOOL_T)


class ExpressionChecker:
    """Checks expressions against the program's symbols.

    ``allowed`` limits which symbol kinds an expression may read: constant contexts
    (const declarations, output defaults, parameter values) allow ``const`` only.
    """

    def __init__(self, symbols: dict[str, Symbol], sink: DiagnosticSink, quiet_names: frozenset[str]):
        self.symbols = symbols
        self.sink = sink
        self.quiet_names = quiet_names
        self.read_sensors: set[int] = set()
        self.read_inputs: set[int] = set()
        self._indices: dict[frozenset[str], NameIndex] = {}

    def names_changed(self) -> None:
        """The symbol table changed: the "did you mean" indices are out of date."""
        self._indices.clear()

    def _readable(self) -> NameIndex:
        """The names the current context may read, indexed once per set of kinds."""
        index = self._indices.get(self._allowed)
        if index is None:
            index = NameIndex(n for n, s in self.symbols.items() if s.kind in self._allowed)
            self._indices[self._allowed] = index
        return index

    # -- entry points ----------------------------------------------------------------
    def check(self, expr: ast.Expr, allowed: frozenset[str], on_sensor: Callable[[int], None] | None = None):
        saved = getattr(self, "_allowed", None), getattr(self, "_on_sensor", None)
        self._allowed = allowed
        self._on_sensor = on_sensor
        try:
            result = self._visit(expr)
        finally:
            self._allowed, self._on_sensor = saved
        if result is not None and result.type.is_array:
            self.sink.error("BN0203", expr.span, f"the array `{_array_name(expr)}` is used as a value",
                            hint="index it (`x[0]`) or reduce it (`max(x)`, `min(x)`, `sum(x)`)")
            return None
        return result

    def expect(self, expr: ast.Expr, want: ir.ValueType, what: str, allowed: frozenset[str],
               on_sensor: Callable[[int], None] | None = None):
        result = self.check(expr, allowed, on_sensor)
        if result is not None and result.type != want:
            self.sink.error("BN0201", expr.span, f"{what} must be {want}, but this expression is {result.type}")
            return None
        return result

    # -- visitors (dispatch on the AST class) ----------------------------------------------
    def _visit(self, node: ast.Expr):
        return getattr(self, f"visit_{type(node).__name__}")(node)

    def visit_Number(self, node: ast.Number):
        if not math.isfinite(node.value):
            self.sink.error("BN0214", node.span, "number is too large for a double")
            return None
        return _real(node.value)

    def visit_Boolean(self, node: ast.Boolean):
        return _bool(node.value)

    def _lookup(self, name: ast.Name) -> Symbol | None:
        symbol = self.symbols.get(name.id)
        if symbol is None:
            if name.id not in self.quiet_names:
                if name.id in FUNCTIONS:
                    self.sink.error("BN0206", name.span, f"`{name.id}` is a function: call it as `{name.id}(…)`")
                else:
                    self.sink.error("BN0104", name.span, f"unknown name `{name.id}`",
                                    hint=did_you_mean(name.id, self._readable()))
            return None
        if symbol.kind not in self._allowed:
            if symbol.kind in ("input", "sensor"):
                self.sink.error("BN0209", name.span,
                                f"this expression must be constant, but `{name.id}` is {KIND_WORDS[symbol.kind]}")
            else:
                self.sink.error("BN0211", name.span,
                                f"`{name.id}` is {KIND_WORDS[symbol.kind]}, which cannot be read in an expression",
                                secondary=symbol.decl.span, secondary_message=f"`{name.id}` declared here")
            return None
        return symbol

    def visit_Name(self, node: ast.Name):
        symbol = self._lookup(node)
        if symbol is None:
            return None
        if symbol.kind == "const":
            return ir.Const(symbol.value, symbol.type)
        if symbol.kind == "input":
            self.read_inputs.add(symbol.index)
            return ir.InputRef(symbol.index, symbol.type)
        self.read_sensors.add(symbol.index)
        if self._on_sensor is not None:
            self._on_sensor(symbol.index)
        return ir.SensorRef(symbol.index, symbol.type or ir.BOOL_T)

    def visit_Index(self, node: ast.Index):
        symbol = self._lookup(node.base)
        if symbol is None:
            return None
        if symbol.kind != "input" or not symbol.type.is_array:
            self.sink.error("BN0203", node.base.span, f"`{node.base.id}` is not an array and cannot be indexed",
                            secondary=symbol.decl.span, secondary_message=f"`{node.base.id}` declared here")
            return None
        index = self.check(node.index, frozenset({"const"}))
        if index is None:
            return None
        if not isinstance(index, ir.Const) or index.type != ir.REAL_T:
            self.sink.error("BN0205", node.index.span, "an index must be a constant integer")
            return None
        value = index.value
        if value != int(value):
            self.sink.error("BN0205", node.index.span, f"an index must be an integer, not {value:g}")
            return None
        if not 0 <= value < symbol.type.size:
            self.sink.error("BN0204", node.index.span,
                            f"index {int(value)} is out of range for `{node.base.id}` "
                            f"(valid: 0..{symbol.type.size - 1})",
                            secondary=symbol.decl.span, secondary_message=f"`{node.base.id}` declared here")
            return None
        self.read_inputs.add(symbol.index)
        return ir.InputElem(symbol.index, int(value), symbol.type.element())

    def visit_Unary(self, node: ast.Unary):
        operand = self.check(node.operand, self._allowed, self._on_sensor)
        if operand is None:
            return None
        want = ir.REAL_T if node.op == "-" else ir.BOOL_T
        if operand.type != want:
            negating_a_truth = node.op == "not" and operand.type == ir.REAL_T
            self.sink.error("BN0201", node.operand.span,
                            f"`{node.op}` needs a {want} operand, but this is {operand.type}",
                            hint="to negate a truth (a real in [0, 1]) in an expression, write `1 - x`"
                            if negating_a_truth else None)
            return None
        if isinstance(operand, ir.Const):
            return _real(-operand.value) if node.op == "-" else _bool(not operand.value)
        return ir.Unary(node.op, operand, want)

    def visit_Binary(self, node: ast.Binary):
        allowed, on_sensor = self._allowed, self._on_sensor
        left = self.check(node.left, allowed, on_sensor)
        right = self.check(node.right, allowed, on_sensor)
        if left is None or right is None:
            return None
        op = node.op
        if op in ir.LOGICAL_OPS:
            operand_types, result = (ir.BOOL_T,), ir.BOOL_T
        elif op in ("==", "!="):
            operand_types, result = (ir.REAL_T, ir.BOOL_T), ir.BOOL_T
        elif op in ir.COMPARISON_OPS:
            operand_types, result = (ir.REAL_T,), ir.BOOL_T
        else:
            operand_types, result = (ir.REAL_T,), ir.REAL_T
        for side, value in ((node.left, left), (node.right, right)):
            if value.type not in operand_types:
                self.sink.error("BN0201", side.span,
                                f"`{op}` needs {' or '.join(map(str, operand_types))} operands, "
                                f"but this is {value.type}")
                return None
        if left.type != right.type:
            self.sink.error("BN0201", node.span, f"`{op}` compares {left.type} with {right.type}")
            return None
        if op == "/" and isinstance(right, ir.Const) and right.value == 0:
            self.sink.error("BN0207", node.right.span, "division by zero")
            return None
        if isinstance(left, ir.Const) and isinstance(right, ir.Const):
            value = fold_binary(op, left.value, right.value)
            return _bool(value) if result == ir.BOOL_T else self._finite(value, node)
        return ir.Binary(op, left, right, result)

    def visit_IfElse(self, node: ast.IfElse):
        allowed, on_sensor = self._allowed, self._on_sensor
        cond = self.expect(node.cond, ir.BOOL_T, "the condition of `if`", allowed, on_sensor)
        then = self.check(node.then, allowed, on_sensor)
        otherwise = self.check(node.otherwise, allowed, on_sensor)
        if cond is None or then is None or otherwise is None:
            return None
        if then.type != otherwise.type:
            self.sink.error("BN0201", node.otherwise.span,
                            f"the branches of `if` differ: `then` is {then.type}, `else` is {otherwise.type}")
            return None
        if isinstance(cond, ir.Const):
            return then if cond.value else otherwise
        return ir.IfElse(cond, then, otherwise, then.type)

    def visit_Call(self, node: ast.Call):
        func = node.func.id
        if func not in FUNCTIONS:
            self.sink.error("BN0212", node.func.span, f"unknown function `{func}`",
                            hint=did_you_mean(func, FUNCTIONS) or f"the functions are {', '.join(FUNCTIONS)}")
            return None
        if func in HELPERS:
            return self._helper(node)
        element = ir.BOOL_T if func in ("any", "all") else ir.REAL_T
        if not node.args:
            self.sink.error("BN0206", node.span, f"`{func}` needs at least one argument")
            return None
        args = [self._visit_argument(a) for a in node.args]
        if any(a is None for a in args):
            return None
        arrays = [a for a in args if a.type.is_array]
        if func == "abs" and (len(args) != 1 or arrays):
            self.sink.error("BN0206", node.span, "`abs` takes exactly one real number")
            return None
        if arrays and len(args) != 1:
            self.sink.error("BN0206", node.span, f"`{func}` takes either one array or several numbers, not both")
            return None
        for source, arg in zip(node.args, args):
            if arg.type.base != element.base:
                self.sink.error("BN0206", source.span,
                                f"`{func}` needs {element.base} arguments, but this is {arg.type}")
                return None
        if all(isinstance(a, ir.Const) for a in args):
            values = [a.value for a in args]
            folded = {"min": _nan_min, "max": _nan_max, "sum": _sum, "abs": lambda v: abs(v[0]),
                      "any": any, "all": all}[func](values)
            return _bool(folded) if element == ir.BOOL_T else self._finite(folded, node)
        return ir.Call(func, tuple(args), element)

    def _helper(self, node: ast.Call):
        """`ramp` and `threshold` as the builtins they stand for (constants folded)."""
        func = node.func.id
        arity = 3 if func == "ramp" else 2
        if len(node.args) != arity:
            self.sink.error("BN0206", node.span, f"`{func}` takes {arity} real numbers")
            return None
        args = [self.expect(a, ir.REAL_T, f"an argument of `{func}`", self._allowed, self._on_sensor) for a in node.args]
        if any(a is None for a in args):
            return None
        if func == "threshold":
            x, level = args
            if isinstance(x, ir.Const) and isinstance(level, ir.Const):
                return _real(1.0 if x.value >= level.value else 0.0)
            return ir.IfElse(ir.Binary(">=", x, level, ir.BOOL_T), _real(1.0), _real(0.0), ir.REAL_T)
        x, zero, full = args
        span = self._binary("-", full, zero)
        if isinstance(span, ir.Const) and span.value == 0.0:
            self.sink.error("BN0206", node.span, "`ramp(x, zero, full)` needs `zero` and `full` to differ")
            return None
        ratio = self._binary("/", self._binary("-", x, zero), span)
        if isinstance(ratio, ir.Const):
            return self._finite(min(max(ratio.value, 0.0), 1.0) if ratio.value == ratio.value else 0.0, node)
        return ir.Call("min", (ir.Call("max", (ratio, _real(0.0)), ir.REAL_T), _real(1.0)), ir.REAL_T)

    @staticmethod
    def _binary(op: str, left, right):
        if isinstance(left, ir.Const) and isinstance(right, ir.Const):
            return _real(fold_binary(op, left.value, right.value))
        return ir.Binary(op, left, right, ir.REAL_T)

    def _finite(self, value: float, node: ast.Expr):
        if math.isfinite(value):
            return _real(value)
        self.sink.error("BN0214", node.span, f"this constant expression is {value} in double arithmetic",
                        hint="a constant must stay within ±1.8e308")
        return None

    def _visit_argument(self, node: ast.Expr):
        """An argument may be a whole array (the only place arrays are values)."""
        if isinstance(node, ast.Name):
            symbol = self.symbols.get(node.id)
            if symbol is not None and symbol.kind == "input" and symbol.type.is_array and "input" in self._allowed:
                self.read_inputs.add(symbol.index)
                return ir.InputRef(symbol.index, symbol.type)
        return self.check(node, self._allowed, self._on_sensor)


def _sum(values) -> float:
    """Left-to-right sum, the order the runtime and the C code use."""
    total = 0.0
    for v in values:
        total += v
    return total


def _nan_min(values) -> float:
    """min that skips nan unless every value is nan (C's fmin; spec/semantics.md)."""
    numbers = [v for v in values if v == v]
    return min(numbers) if numbers else math.nan


def _nan_max(values) -> float:
    numbers = [v for v in values if v == v]
    return max(numbers) if numbers else math.nan


def _array_name(expr: ast.Expr) -> str:
    return expr.id if isinstance(expr, ast.Name) else "value"
