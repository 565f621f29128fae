"""The two precisions a network's `real` values can run in: IEEE-754 double or float.

``double`` is the default everywhere.  ``float`` (binary32) is for targets whose hardware
has only single precision (Cortex-M4F, M33): every engine that honours it rounds every
input, parameter, constant and the result of every operation to binary32, in the same
order as under double, so the interpreter and the generated C still agree to the bit
(spec/semantics.md section 15).  This module is the one place that names the precisions
and rounds a Python float to binary32; it needs no numpy, because the language layer
(`bndsl.rules`, `bndsl.codegen`) computes the constant tables with it.
"""

from __future__ import annotations

import math
import struct
from typing import Callable

DOUBLE = "double"
FLOAT = "float"
REALS = (DOUBLE, FLOAT)

C_TYPES = {DOUBLE: "double", FLOAT: "float"}
"""The C type of a `real` value in each precision."""

C_SUFFIXES = {DOUBLE: "", FLOAT: "f"}
"""The suffix of a C floating literal of that type."""

FLOAT_MAX = 3.4028234663852886e38


def to_float32(value: float) -> float:
    """``value`` rounded to the nearest binary32 (ties to even), as a Python float: the
    conversion C's ``(float)x`` makes; values beyond the largest float round to ±inf."""
    try:
        return struct.unpack("<f", struct.pack("<f", value))[0]
    except OverflowError:       # struct refuses what rounds to infinity; C gives ±inf
        return math.copysign(math.inf, value)


def rounding(real: str) -> Callable[[float], float]:
    """The rounding of precision ``real``: `to_float32` for float, `float` for double."""
    if real == FLOAT:
        return to_float32
    if real == DOUBLE:
        return float
    raise ValueError(f"unknown real type `{real}` (expected one of {', '.join(REALS)})")


def check(real: str | None) -> str:
    """``real`` (None: double), or ValueError naming the precisions."""
    if real is None:
        return DOUBLE
    rounding(real)
    return real
