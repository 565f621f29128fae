"""Typed IR expressions → C99 expressions.

Every IR node becomes one fully parenthesized C expression, so C's precedence never
matters.  ``real`` is ``double`` (or ``float``) with IEEE-754 semantics, exactly as in the interpreter
(``x / 0`` is ±inf or nan, comparisons with nan are false, ``!=`` true); ``bool`` is an
``int`` that is 0 or 1.  ``and``/``or`` become ``&&``/``||``: expressions have no side
effects, so short-circuiting gives the values of evaluating both sides.

Builtins over arrays and the nan-aware ``min``/``max`` are calls to small static helpers
whose bodies live in the template; `ExpressionEmitter.helpers` records which ones an
expression used so the template emits only those (an unused static function is a
``-Wall`` error).
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass
from typing import Callable, Iterator

from bndsl import ir, reals
from bndsl.codegen.numbers import c_bool, c_real


TREE_LIMIT = 16
"""Real arrays up to this size get their min and max as a tree written out (`_tree`)."""


@dataclass(frozen=True)
class SharedReduction:
    """A reduction over an input array that several sensors or goals read, computed once
    per perception into ``local`` (of C type ``ctype``) by ``call``."""

    ctype: str
    local: str
    call: str


def array_calls(expr: ir.Expr) -> Iterator[tuple[str, ir.Expr]]:
    """The builtins over a whole array input that ``expr`` calls, as ``(func, argument)``,
    in the order its C text prints them."""
    if isinstance(expr, ir.Unary):
        yield from array_calls(expr.operand)
    elif isinstance(expr, ir.Binary):
        yield from array_calls(expr.left)
        yield from array_calls(expr.right)
    elif isinstance(expr, ir.IfElse):
        for part in (expr.cond, expr.then, expr.otherwise):
            yield from array_calls(part)
    elif isinstance(expr, ir.Call):
        if expr.func != "abs" and len(expr.args) == 1 and expr.args[0].type.is_array:
            yield expr.func, expr.args[0]
        else:
            for arg in expr.args:
                yield from array_calls(arg)


class ExpressionEmitter:
    """Emits C for expressions of one network.

    ``input_member(i)`` is the C lvalue of input *i* (``in->ir``), ``sensor(i)`` the C
    expression of sensor *i*'s truth in the current tick, ``prefix`` the network's
    identifier prefix used for the helpers' names, ``real`` the precision of `real`
    values (`bndsl.reals`: ``float`` gives float literals and ``fabsf``)."""

    def __init__(self, prefix: str, inputs: tuple[ir.Input, ...], input_member: Callable[[int], str],
                 sensor: Callable[[int], str], real: str = reals.DOUBLE) -> None:
        self.prefix = prefix
        self.real = real
        self.ctype = reals.C_TYPES[real]
        self.inputs = inputs
        self.input_member = input_member
        self.sensor = sensor
        self.helpers: set[str] = set()
        self.trees: dict[tuple[str, int], str] = {}   # (min|max, n): the body of NAME_max_array<n>
        self._shared: dict[tuple[str, int], str] = {}

    def share(self, exprs: list[ir.Expr]) -> list[SharedReduction]:
        """From now until `stop_sharing`, a builtin over an array that ``exprs`` call more
        than once (Khepera reads max(ir) twice) is emitted as a local computed once; the
        locals and their calls are returned, in the order the calls first print.  Exact:
        the helpers are pure and always in range, so evaluating one up front, even where
        only one branch of a conditional used it, changes no value."""
        calls = [(func, arg) for expr in exprs for func, arg in array_calls(expr)]
        times = Counter((func, arg.index) for func, arg in calls)
        first = {}
        for func, arg in calls:
            first.setdefault((func, arg.index), arg)
        shared = [key for key in first if times[key] > 1]
        reductions = [SharedReduction("int" if func in ("any", "all") else self.ctype, f"reduced{n}",
                                      self._array_call(func, first[(func, index)]))
                      for n, (func, index) in enumerate(shared)]
        self._shared = {key: r.local for key, r in zip(shared, reductions)}
        return reductions

    def stop_sharing(self) -> None:
        self._shared = {}

    def emit(self, expr: ir.Expr) -> str:
        return getattr(self, f"visit_{type(expr).__name__}")(expr)

    def emit_real(self, expr: ir.Expr) -> str:
        """``expr`` as a real (a bool counts as 1.0 or 0.0)."""
        text = self.emit(expr)
        return f"(({self.ctype}){text})" if expr.type.base == ir.BOOL else text

    def _helper(self, name: str) -> str:
        self.helpers.add(name)
        return f"{self.prefix}_{name}"

    # --- leaves ------------------------------------------------------------------------

    def visit_Const(self, expr: ir.Const) -> str:
        if expr.type.base == ir.BOOL:
            return c_bool(bool(expr.value))
        return c_real(float(expr.value), self.real)

    def visit_InputRef(self, expr: ir.InputRef) -> str:
        if expr.type.is_array:
            raise ValueError("an array input is only valid as the argument of a builtin")
        member = self.input_member(expr.index)
        return f"({member} != 0)" if expr.type.base == ir.BOOL else member

    def visit_InputElem(self, expr: ir.InputElem) -> str:
        size = self.inputs[expr.index].type.size
        if size is None or not 0 <= expr.element < size:
            raise ValueError(f"element {expr.element} of input {self.inputs[expr.index].name} is out of range")
        member = f"{self.input_member(expr.index)}[{expr.element}]"
        return f"({member} != 0)" if expr.type.base == ir.BOOL else member

    def visit_SensorRef(self, expr: ir.SensorRef) -> str:
        return self.sensor(expr.index)

    # --- operators ---------------------------------------------------------------------

    def visit_Unary(self, expr: ir.Unary) -> str:
        operand = self.emit(expr.operand)
        if expr.op == "-":
            return f"(-{operand})"
        if expr.op == "not":
            return f"(!{operand})"
        raise ValueError(f"unknown unary operator {expr.op!r}")

    def visit_Binary(self, expr: ir.Binary) -> str:
        left, right = self.emit(expr.left), self.emit(expr.right)
        if expr.op in ir.ARITHMETIC_OPS or expr.op in ir.COMPARISON_OPS:
            return f"({left} {expr.op} {right})"
        if expr.op == "and":
            return f"({left} && {right})"
        if expr.op == "or":
            return f"({left} || {right})"
        raise ValueError(f"unknown binary operator {expr.op!r}")

    def visit_IfElse(self, expr: ir.IfElse) -> str:
        if expr.type.base == ir.REAL:
            then, otherwise = self.emit_real(expr.then), self.emit_real(expr.otherwise)
        else:
            then, otherwise = self.emit(expr.then), self.emit(expr.otherwise)
        return f"({self.emit(expr.cond)} ? {then} : {otherwise})"

    def visit_Call(self, expr: ir.Call) -> str:
        func, args = expr.func, expr.args
        if func == "abs":
            return f"{'fabs' if self.real == reals.DOUBLE else 'fabsf'}({self.emit_real(args[0])})"
        if len(args) == 1 and args[0].type.is_array:
            return self._array_call(func, args[0])
        if func in ("min", "max"):
            text = self.emit_real(args[0])
            for arg in args[1:]:
                text = f"{self._helper(func + '2')}({text}, {self.emit_real(arg)})"
            return text
        if func == "sum":
            return f"({c_real(0.0, self.real)} + " + " + ".join(self.emit_real(a) for a in args) + ")"
        if func in ("any", "all"):
            joiner = " || " if func == "any" else " && "
            return "(" + joiner.join(self.emit(a) for a in args) + ")"
        raise ValueError(f"unknown builtin {func!r}")

    def _array_call(self, func: str, arg: ir.Expr) -> str:
        if not isinstance(arg, ir.InputRef):
            raise ValueError("builtins take arrays only as whole inputs")
        local = self._shared.get((func, arg.index))
        if local is not None:
            return local
        size = self.inputs[arg.index].type.size
        kind = "bool" if arg.type.base == ir.BOOL else "real"
        if func in ("any", "all"):
            if kind != "bool":
                raise ValueError(f"{func} needs a bool array")
            return f"{self._helper(func + '_array')}({self.input_member(arg.index)}, {size})"
        if func == "sum" and kind == "bool":
            return f"{self._helper('sum_bool_array')}({self.input_member(arg.index)}, {size})"
        if func in ("min", "max", "sum"):
            if kind != "real":
                raise ValueError(f"{func} needs a real array")
            if func != "sum" and size <= TREE_LIMIT:
                return f"{self._tree(func, size)}({self.input_member(arg.index)})"
            return f"{self._helper(func + '_array')}({self.input_member(arg.index)}, {size})"
        raise ValueError(f"unknown builtin {func!r}")

    def _tree(self, func: str, n: int) -> str:
        """``NAME_max_array<n>``: the array's min or max as a balanced tree of the two-argument
        helper over contiguous halves.  Exact: that helper keeps the first of equal values
        and skips nan, so combining the results of two adjacent runs gives the result of the
        whole run, and the value is the left-to-right loop's of spec/semantics.md section 9;
        the tree's depth, log2 n, is the latency a loop's n - 1 dependent steps would be."""
        pair = self._helper(func + "2") if n > 1 else ""

        def part(lo: int, hi: int) -> str:
            if hi - lo == 1:
                return f"x[{lo}]"
            mid = (lo + hi) // 2
            return f"{pair}({part(lo, mid)}, {part(mid, hi)})"
        self.trees[(func, n)] = part(0, n)
        return f"{self.prefix}_{func}_array{n}"
