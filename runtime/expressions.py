"""Typed IR expressions compiled once to Python functions, with C's IEEE-754 semantics.

Why compile: a tick evaluates every sensor and goal expression, and the Khepera target
(>= 20,000 ticks/s) leaves a few microseconds for all of them.  Walking the IR tree per
tick costs ten times more than running a Python function generated from it once.

Why these helper functions: Python floats differ from C doubles in three places, and the
C backend generates C from the same IR, so both must agree exactly
(`spec/semantics.md`, "Expressions"):

- ``x / 0`` raises in Python; here it is ±inf or nan as in C (`ieee_divide`);
- builtin ``min``/``max`` keep a leading nan; here nan arguments are skipped unless every
  argument is nan, and of equal values the first listed wins (`nan_min`, `nan_max`);
- builtin ``sum`` of floats is compensated from Python 3.12; here it adds left to right
  from ``0.0`` as a C loop does (`sequential_sum`).

A compiled expression is a function of ``v`` (the input values in declaration order:
float or bool for scalars, a tuple for arrays) and ``s`` (the truth of every sensor).
"""

from __future__ import annotations

import math
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from bndsl import ir, reals

INF = math.inf
NAN = math.nan


def ieee_divide(a: float, b: float) -> float:
    """IEEE-754 division as C computes it: a zero divisor gives ±inf, or nan for 0/0 and nan/0."""
    if b != 0.0:
        return a / b
    if a != a or a == 0.0:
        return NAN
    return math.copysign(INF, a) * math.copysign(1.0, b)


def _skipping_nan(pick, values: Sequence[float]) -> float:
    """``pick`` (builtin min or max) over the non-nan values; nan when all are nan.

    The builtins already skip nan after the first element (a comparison with nan is
    false), so only a leading nan needs the slow path.
    """
    m = pick(values)
    if m != m:
        rest = [x for x in values if x == x]
        return pick(rest) if rest else m
    return m


def nan_min(values: Sequence[float]) -> float:
    """The smallest non-nan value (nan only when every value is nan); ties keep the first.

    Same result as the C loop ``m = x[0]; for i: if (x[i] < m || m != m) m = x[i];``.
    """
    return _skipping_nan(min, values)


def nan_max(values: Sequence[float]) -> float:
    """The largest non-nan value (nan only when every value is nan); ties keep the first."""
    return _skipping_nan(max, values)


def nan_min2(a: float, b: float) -> float:
    """`nan_min` of two scalars without building a sequence (``ramp`` clamps with them)."""
    return a if a <= b or b != b else b


def nan_max2(a: float, b: float) -> float:
    """`nan_max` of two scalars without building a sequence."""
    return a if a >= b or b != b else b


def sequential_sum(values: Sequence[float]) -> float:
    """Left-to-right sum starting from 0.0 (a C ``for`` loop), not Python's compensated sum."""
    total = 0.0
    for x in values:
        total += x
    return total


def clip_goal(value: float | bool) -> float:
    """A goal's activation: ``value`` clipped to [0, 1]; a bool is 1/0; nan (and -0.0) give 0.0."""
    x = float(value)
    if not x > 0.0:
        return 0.0
    return 1.0 if x > 1.0 else x


#: Names the generated code may use, bound once into every compiled function's globals.
RUNTIME_GLOBALS: dict[str, Any] = {
    "__builtins__": {},
    "_div": ieee_divide,
    "_min": nan_min,
    "_max": nan_max,
    "_min2": nan_min2,
    "_max2": nan_max2,
    "_sum": sequential_sum,
    "_abs": abs,
    "_any": any,
    "_all": all,
    "_float": float,
    "_bool": bool,
    "_INF": INF,
    "_NAN": NAN,
    "_clip": clip_goal,
}


def _float32_divide(a, b):
    """`ieee_divide` in float32: both operands rounded to float32 (literals are already)."""
    return np.float32(ieee_divide(np.float32(a), np.float32(b)))


def _float32_sum(values):
    """`sequential_sum` from a float32 zero: each addition rounds to float32."""
    total = np.float32(0.0)
    for x in values:
        total = total + x
    return total


FLOAT_GLOBALS: dict[str, Any] = {
    **RUNTIME_GLOBALS,
    "_R": np.float32,
    "_div": _float32_divide,
    "_sum": _float32_sum,
    "_float": lambda value: float(np.float32(value)),
    "_INF": np.float32(INF),
    "_NAN": np.float32(NAN),
}
"""The helpers of float code: the same rules over numpy float32 values.  ``_float`` (the
cast of outputs and of counted bools) gives a Python float holding a float32 value."""

_CALLS = {"min": "_min", "max": "_max", "sum": "_sum", "any": "_any", "all": "_all"}


def real_literal(value: float) -> str:
    if value != value:
        return "_NAN"
    if value == INF:
        return "_INF"
    if value == -INF:
        return "(-_INF)"
    return repr(float(value))


def float32_literal(value: float) -> str:
    """A float32 constant: the nearest float32 to ``value``, as numpy's scalar."""
    if value != value or value in (INF, -INF):
        return real_literal(value)
    return f"_R({repr(float(value))})"


def to_python(expr: ir.Expr, real: str = reals.DOUBLE) -> str:
    """Python source for ``expr`` over ``v`` (inputs) and ``s`` (sensor truths).

    Real-typed results are floats, bool-typed results are bools, in every case
    (``sum`` of a bool array counts its true elements as 1.0 each).  With ``real`` float
    the code runs over numpy float32 values (`FLOAT_GLOBALS`): its literals are float32
    constants, so every operation rounds to float32 as C's float arithmetic does.
    """
    literal = real_literal if real == reals.DOUBLE else float32_literal
    double = real == reals.DOUBLE

    def to_python(expr: ir.Expr) -> str:
        return _emit(expr, to_python, literal, double)
    return to_python(expr)


def _emit(expr: ir.Expr, to_python: Callable[[ir.Expr], str], real_literal: Callable[[float], str],
          double: bool = True) -> str:
    """One node of `to_python`, the children through ``to_python``.  In double, a division
    by a nonzero constant is Python's own (`ieee_divide` divides the same way); min and max
    of two scalars call the two-argument helpers (no tuple per value)."""
    if isinstance(expr, ir.Const):
        if expr.type.base == ir.BOOL:
            return "True" if expr.value else "False"
        return real_literal(float(expr.value))
    if isinstance(expr, ir.InputRef):
        if expr.type.is_array:
            return f"v[{expr.index}]"
        return f"v[{expr.index}]"
    if isinstance(expr, ir.InputElem):
        return f"v[{expr.index}][{expr.element}]"
    if isinstance(expr, ir.SensorRef):
        return f"s[{expr.index}]"
    if isinstance(expr, ir.Unary):
        operand = to_python(expr.operand)
        if expr.op == "-":
            return f"(-{operand})"
        if expr.op == "not":
            return f"(not {operand})"
        raise ValueError(f"unknown unary operator {expr.op!r}")
    if isinstance(expr, ir.Binary):
        left, right = to_python(expr.left), to_python(expr.right)
        if expr.op == "/":
            if double and isinstance(expr.right, ir.Const) and expr.right.type.base != ir.BOOL \
                    and float(expr.right.value) != 0.0 and float(expr.right.value) == float(expr.right.value):
                return f"({left} / {right})"
            return f"_div({left}, {right})"
        if expr.op in ("+", "-", "*"):
            return f"({left} {expr.op} {right})"
        if expr.op in ir.COMPARISON_OPS:
            return f"({left} {expr.op} {right})"
        if expr.op in ir.LOGICAL_OPS:
            # Both sides are bools without side effects, so short-circuiting is invisible.
            return f"_bool({left} {expr.op} {right})"
        raise ValueError(f"unknown binary operator {expr.op!r}")
    if isinstance(expr, ir.IfElse):
        return f"({to_python(expr.then)} if {to_python(expr.cond)} else {to_python(expr.otherwise)})"
    if isinstance(expr, ir.Call):
        if expr.func == "abs":
            return f"_abs({to_python(expr.args[0])})"
        if expr.func not in _CALLS:
            raise ValueError(f"unknown builtin {expr.func!r}")
        if expr.func in ("min", "max") and len(expr.args) == 2 \
                and not any(a.type.is_array for a in expr.args):
            return f"{_CALLS[expr.func]}2({to_python(expr.args[0])}, {to_python(expr.args[1])})"
        if len(expr.args) == 1 and expr.args[0].type.is_array:
            values = to_python(expr.args[0])
        else:
            values = "(" + "".join(f"{to_python(a)}, " for a in expr.args) + ")"
        if expr.func == "sum" and _is_bool_array(expr.args):
            values = f"[_float(x) for x in {values}]"
        return f"{_CALLS[expr.func]}({values})"
    raise TypeError(f"not an IR expression: {expr!r}")


def _is_bool_array(args: tuple[ir.Expr, ...]) -> bool:
    return any(a.type.base == ir.BOOL for a in args)


def compile_function(name: str, params: str, body_lines: list[str], filename: str,
                     real: str = reals.DOUBLE) -> Callable:
    """Compile ``def name(params): body`` with the runtime helpers (of precision ``real``)
    as its globals."""
    source = f"def {name}({params}):\n" + "".join(f"    {line}\n" for line in body_lines or ["pass"])
    namespace: dict[str, Any] = dict(RUNTIME_GLOBALS if real == reals.DOUBLE else FLOAT_GLOBALS)
    exec(compile(source, filename, "exec"), namespace)
    function = namespace[name]
    function.__source__ = source  # kept for debugging and for tests that read the code
    return function


def compile_expression(expr: ir.Expr, real: str = reals.DOUBLE) -> Callable[[Sequence[Any], Sequence[bool]], Any]:
    """``f(v, s)`` computing ``expr`` (v: input values by index, s: sensor truths) in
    precision ``real``."""
    cast = "_bool" if expr.type.base == ir.BOOL else "_float"
    return compile_function("expression", "v, s", [f"return {cast}({to_python(expr, real)})"], "<bn expression>",
                            real)


def evaluate(expr: ir.Expr, network: ir.Network, inputs: Mapping[str, Any],
             truths: Sequence[bool] | None = None) -> float | bool:
    """The value of ``expr`` for ``inputs`` (input name -> value), e.g. the plan's `score`.

    ``truths`` gives the sensor truths when the expression reads sensors.  Compiles on
    every call: hosts that evaluate one expression often should keep `compile_expression`.
    """
    values = tuple(_plain(inputs[i.name]) for i in network.inputs)
    return compile_expression(expr)(values, tuple(truths or ()))


def _plain(value: Any) -> Any:
    if isinstance(value, (list, tuple)):
        return tuple(value)
    if hasattr(value, "tolist"):
        value = value.tolist()
        return tuple(value) if isinstance(value, list) else value
    return value


def reads_sensor(expr: ir.Expr | None) -> bool:
    """Whether ``expr`` reads a sensor (then the compiled code needs the truth list)."""
    return bool(sensor_refs(expr, set()))


def sensor_refs(expr: ir.Expr | None, into: set[int]) -> set[int]:
    """The indices of the sensors ``expr`` reads, added to ``into``."""
    if isinstance(expr, ir.SensorRef):
        into.add(expr.index)
    elif isinstance(expr, ir.Unary):
        sensor_refs(expr.operand, into)
    elif isinstance(expr, ir.Binary):
        sensor_refs(expr.left, into)
        sensor_refs(expr.right, into)
    elif isinstance(expr, ir.IfElse):
        for e in (expr.cond, expr.then, expr.otherwise):
            sensor_refs(e, into)
    elif isinstance(expr, ir.Call):
        for a in expr.args:
            sensor_refs(a, into)
    return into
