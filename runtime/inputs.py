"""Checking and converting one tick's inputs against a network's declarations.

Hosts hand in JSON values, Python numbers, numpy scalars and arrays; the compiled
expressions want floats, bools and tuples.  Every rule of spec/semantics.md section 8
lives here, and every failure is an `InputValueError` with a one-line message naming
the input, which `bnc step` prefixes with the file and line.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from bndsl import ir


class InputValueError(ValueError):
    """An input mapping does not fit the network's declared inputs (one-line message)."""


FLOAT_ONLY = {float}


def _describe(value: Any) -> str:
    if value is None:
        return "null"
    if isinstance(value, (bool, np.bool_)):
        return "true" if value else "false"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, (list, tuple, np.ndarray)):
        return "a list"
    if isinstance(value, dict):
        return "an object"
    return repr(value)


def convert_value(name: str, base: str, size: int | None, value: Any):
    """``value`` as the compiled code wants it: float or bool, a tuple for an array."""
    if size is None:
        return _convert_scalar(name, base, value)
    if isinstance(value, np.ndarray):
        if value.ndim != 1:
            raise InputValueError(f"input `{name}` needs a list of {size} {_plural(base)}, got a {value.ndim}-d array")
        value = value.tolist()
    elif not isinstance(value, (list, tuple)):
        raise InputValueError(f"input `{name}` needs a list of {size} {_plural(base)}, got {_describe(value)}")
    if len(value) != size:
        raise InputValueError(f"input `{name}` needs {size} values, got {len(value)}")
    kinds = set(map(type, value))
    if base == ir.REAL:
        if kinds <= {float}:
            return tuple(value)
        if kinds <= {float, int}:
            return tuple(map(float, value))
    elif kinds <= {bool}:
        return tuple(value)
    return tuple(_convert_scalar(f"{name}[{i}]", base, x, element=True) for i, x in enumerate(value))


def _plural(base: str) -> str:
    return "numbers" if base == ir.REAL else "booleans"


def _convert_scalar(name: str, base: str, value: Any, element: bool = False):
    what = "element" if element else "input"
    kind = type(value)
    if base == ir.REAL:
        if kind is float:
            return value
        if kind is int or isinstance(value, (np.integer, np.floating)) or (
                isinstance(value, int) and not isinstance(value, bool)):
            try:
                return float(value)
            except OverflowError:
                raise InputValueError(f"{what} `{name}` is too large for a real") from None
        raise InputValueError(f"{what} `{name}` must be a number, got {_describe(value)}")
    if kind is bool or isinstance(value, np.bool_):
        return bool(value)
    raise InputValueError(f"{what} `{name}` must be true or false, got {_describe(value)}")


def convert_count(name: str, value: Any) -> int:
    """A state proposition's count from a host value: true -> 1, false -> 0, n >= 0 -> n."""
    if isinstance(value, (bool, np.bool_)):
        return int(bool(value))
    if isinstance(value, (int, np.integer)) and value >= 0:
        return int(value)
    raise InputValueError(f"state proposition `{name}` must be true, false or a count >= 0, got {_describe(value)}")
