"""Numbers as C99 literals that read back to exactly the same double.

Python's ``repr`` of a float is the shortest decimal string that round-trips, and C99's
``strtod`` (which a conforming compiler's literal conversion matches) reads it back to the
same double, so ``repr`` is the literal.  Infinities and nan have no literal; they are
spelled with `math.h`'s macros.  Negative numbers are parenthesized so that ``a - -1.0``
never becomes the token ``--``.
"""

from __future__ import annotations

import math

from bndsl import reals


def c_double(value: float) -> str:
    """A C expression of type double equal to ``value`` bit for bit (sign of zero included)."""
    value = float(value)
    if math.isnan(value):
        return "NAN"
    if math.isinf(value):
        return "HUGE_VAL" if value > 0 else "(-HUGE_VAL)"
    text = repr(value)
    if "e" not in text and "." not in text:  # repr always has one of them; belt and braces
        text += ".0"
    return f"({text})" if text.startswith("-") else text


def c_real(value: float, real: str = reals.DOUBLE) -> str:
    """A C expression of the `real` type of precision ``real`` (`bndsl.reals`) equal to
    ``value`` rounded to that precision: for float, the ``repr`` of the rounded value
    (widened to double, so exact) with the ``f`` suffix, and ``HUGE_VALF`` for infinity."""
    if real == reals.DOUBLE:
        return c_double(value)
    value = reals.to_float32(float(value))
    if math.isinf(value):
        return "HUGE_VALF" if value > 0 else "(-HUGE_VALF)"
    text = c_double(value)
    return text if text == "NAN" else text.replace(")", "f)") if text.startswith("(") else text + "f"


def c_bool(value: bool) -> str:
    return "1" if value else "0"
