"""Reading, checking and converting one tick's inputs against a network's declarations.

Hosts hand in JSON values, Python numbers, numpy scalars and arrays; the compiled
expressions want floats, bools and tuples.  Every rule of spec/semantics.md section 8
lives here, and every failure is an `InputValueError` with a one-line message naming
the input, which `bnc step` prefixes with the file and line.

Input files are read line by line within fixed limits (`MAX_LINE_CHARS`, `MAX_NESTING`,
integers that fit a double where a real is wanted, counts that fit the C backend's int),
so a hostile file — a value nested 100,000 deep, a 5,000-digit number, ``/dev/zero`` — is
one clear error, and no limit depends on the interpreter's recursion depth or on free
memory.  JSON's ``NaN`` and ``Infinity`` tokens (and ``1e400``, an infinite double) stay
accepted: spec/semantics.md section 8 lets files exercise the IEEE-754 rules.
"""

from __future__ import annotations

import json
import re
import sys
from typing import Any, Iterator, TextIO

import numpy as np

from bndsl import ir


class InputValueError(ValueError):
    """An input mapping does not fit the network's declared inputs (one-line message)."""


FLOAT_ONLY = {float}

MAX_LINE_CHARS = 1 << 20
"""One input line (one tick) holds at most 1 MiB of text."""

MAX_NESTING = 32
"""Brackets nest at most this deep in one input line (a tick's inputs need 2)."""

MAX_COUNT = 2**31 - 1
"""The largest state-proposition count (the C backend's ``int``)."""

_STRING = re.compile(r'"(?:[^"\\]|\\.)*"')
_BRACKET = re.compile(r"[\[{]|[\]}]")


def read_lines(stream: TextIO, name: str) -> Iterator[tuple[int, str]]:
    """(line number, text) of each non-blank line of ``stream``, at most `MAX_LINE_CHARS`
    each; `InputValueError` naming ``name`` and the line for a longer line or bad UTF-8."""
    number = 0
    while True:
        number += 1
        try:
            line = stream.readline(MAX_LINE_CHARS + 1)
        except UnicodeDecodeError:
            raise InputValueError(f"{name}:{number}: not valid UTF-8") from None
        if not line:
            return
        if len(line) > MAX_LINE_CHARS and not line.endswith("\n"):
            raise InputValueError(f"{name}:{number}: the line is longer than {MAX_LINE_CHARS} characters")
        if line.strip():
            yield number, line


def parse_line(text: str) -> Any:
    """The JSON value of one input line, within the limits of the module docstring;
    `InputValueError` (one line, no file name) otherwise."""
    if text.count("[") + text.count("{") > MAX_NESTING and _nesting(text) > MAX_NESTING:
        raise InputValueError(f"values nest more than {MAX_NESTING} deep")
    try:
        value = json.loads(text)
    except json.JSONDecodeError as exc:
        raise InputValueError(f"malformed JSON: {exc.msg} (column {exc.colno})") from None
    except ValueError:                        # int() refusing thousands of digits
        raise InputValueError(f"a number has more than {sys.get_int_max_str_digits()} digits") from None
    except RecursionError:                    # not reached within MAX_NESTING; kept as a guard
        raise InputValueError(f"values nest more than {MAX_NESTING} deep") from None
    return value


def _nesting(text: str) -> int:
    """The deepest bracket nesting of ``text`` outside strings, in one pass, no recursion."""
    depth = deepest = 0
    for bracket in _BRACKET.findall(_STRING.sub("", text)):
        depth += 1 if bracket in "[{" else -1
        deepest = max(deepest, depth)
    return deepest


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
            try:
                return tuple(map(float, value))
            except OverflowError:
                raise InputValueError(f"input `{name}` holds a number too large for a real") from None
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
    if isinstance(value, (int, np.integer)) and 0 <= value <= MAX_COUNT:
        return int(value)
    raise InputValueError(f"state proposition `{name}` must be true, false or a count from 0 to {MAX_COUNT}, "
                          f"got {_describe(value) if not isinstance(value, int) or value < 0 else 'a larger count'}")
