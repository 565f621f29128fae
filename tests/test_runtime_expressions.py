"""Compiled expressions (runtime.expressions) against the oracle's tree walker, bit for bit:
IEEE-754 division, nan in min/max/comparisons, left-to-right sums, goal clipping."""

from __future__ import annotations

import math

from hypothesis import given, settings
from hypothesis import strategies as st

from bndsl import ir
from oracle import clip, evaluate
from bndsl.runtime.expressions import (clip_goal, compile_expression, ieee_divide, nan_max, nan_max2, nan_min, nan_min2,
                                       sequential_sum)
from strategies import ARRAY, bool_exprs, real_exprs, real_values

inputs = st.tuples(real_values, real_values, st.lists(real_values, min_size=ARRAY, max_size=ARRAY), st.booleans())


def same(a, b) -> bool:
    """Equal as IEEE values: nan equals nan, and 0.0 differs from -0.0."""
    if isinstance(a, bool) or isinstance(b, bool):
        return a is b or (type(a) is type(b) and a == b)
    if a != a:
        return b != b
    return a == b and math.copysign(1.0, a) == math.copysign(1.0, b)


@settings(max_examples=300, deadline=None)
@given(real_exprs(), inputs)
def test_compiled_real_expressions_equal_the_oracle(expr, values):
    v = (values[0], values[1], tuple(values[2]), values[3])
    got = compile_expression(expr)(v, ())
    want = float(evaluate(expr, [values[0], values[1], list(values[2]), values[3]], []))
    assert same(got, want), (expr, values, got, want)


@settings(max_examples=200, deadline=None)
@given(bool_exprs(), inputs)
def test_compiled_bool_expressions_equal_the_oracle(expr, values):
    v = (values[0], values[1], tuple(values[2]), values[3])
    got = compile_expression(expr)(v, ())
    assert got is bool(evaluate(expr, [values[0], values[1], list(values[2]), values[3]], []))


@given(st.one_of(real_values, st.booleans()))
def test_goal_clipping_matches_the_oracle(x):
    assert same(clip_goal(x), clip(x))
    assert 0.0 <= clip_goal(x) <= 1.0


def test_division_by_zero_follows_c():
    assert ieee_divide(1.0, 0.0) == math.inf
    assert ieee_divide(1.0, -0.0) == -math.inf
    assert ieee_divide(-2.0, 0.0) == -math.inf
    assert ieee_divide(-2.0, -0.0) == math.inf
    assert math.isnan(ieee_divide(0.0, 0.0)) and math.isnan(ieee_divide(math.nan, 0.0))
    assert ieee_divide(math.inf, 0.0) == math.inf


def test_min_max_skip_nan_and_keep_the_first_of_equals():
    nan = math.nan
    assert nan_min([nan, 3.0, 1.0]) == 1.0 and nan_max([nan, 3.0, 1.0]) == 3.0
    assert nan_min([2.0, nan]) == 2.0
    assert math.isnan(nan_min([nan, nan]))
    assert math.copysign(1.0, nan_min([-0.0, 0.0])) == -1.0
    assert math.copysign(1.0, nan_max([0.0, -0.0])) == 1.0


def test_two_argument_min_max_pick_what_the_sequence_forms_pick():
    """The helpers `min(a, b)`/`max(a, b)` compile to, on nan, ±0.0, ±inf and equals."""
    specials = [math.nan, -0.0, 0.0, 1.0, -1.0, math.inf, -math.inf, True, False]
    for a in specials:
        for b in specials:
            assert same(nan_min2(a, b), nan_min([a, b])) and nan_min2(a, b) is nan_min([a, b]), (a, b)
            assert same(nan_max2(a, b), nan_max([a, b])) and nan_max2(a, b) is nan_max([a, b]), (a, b)


def test_division_by_a_constant_is_ieee_division():
    """A nonzero constant divisor compiles to Python's division: the same value as
    `ieee_divide` for every dividend, nan and the infinities included."""
    for divisor in (-900.0, 3.0, 1e-310, math.inf):
        for x in (0.0, -0.0, 1.0, -7.5, 1e308, math.inf, math.nan):
            expr = ir.Binary("/", ir.Const(x, ir.REAL_T), ir.Const(divisor, ir.REAL_T), ir.REAL_T)
            assert same(compile_expression(expr)((), ()), ieee_divide(x, divisor)), (x, divisor)


def test_sum_is_left_to_right_not_compensated():
    values = [1e16, 1.0, -1e16]
    assert sequential_sum(values) == (0.0 + 1e16 + 1.0) - 1e16 == 0.0
    assert sequential_sum([1e308, 1e308, -1e308]) == math.inf


def test_a_real_literal_survives_compilation_exactly():
    for x in (0.1, -0.0, 5e-324, 1e308, math.inf, -math.inf):
        got = compile_expression(ir.Const(x, ir.REAL_T))((), ())
        assert same(got, x)
    assert math.isnan(compile_expression(ir.Const(math.nan, ir.REAL_T))((), ()))
