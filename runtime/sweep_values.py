"""The value grammar of settings given on the command line: ``--param NAME=VALUES`` and the
single-valued overrides (``--depth 4``, ``--breadth 2``).

Both read a value the way the checker reads it in a program's `params`/`plan` block: the
setting's catalogue entry (`bndsl.settings`) says its kind and valid range, and a number
must also be finite *as a float* (``1e400`` is a finite decimal but an infinite float), so
one setting has one rule wherever it comes from.
"""

from __future__ import annotations

import difflib
import math
from dataclasses import dataclass
from decimal import Decimal, InvalidOperation
from typing import Any

from bndsl.settings import PARAMS, PLAN, SettingSpec

MAX_VALUES = 10_000


class SweepError(ValueError):
    """A sweep that cannot be run as asked (bad parameter, mismatched resume); one line."""


@dataclass(frozen=True)
class Parameter:
    """One swept setting: its catalogue entry, the block it lives in, and its values.

    Values are kept as the user would write them — float for numbers, int for integers,
    bool, or a word (``score`` takes ``paper`` or ``default``) — and turned into the IR's
    value only by `sweep_definition.apply_setting`.
    """

    name: str
    section: str                       # "params" or "plan"
    spec: SettingSpec
    values: tuple


def resolve_setting(name: str) -> tuple[str, SettingSpec]:
    """(block, catalogue entry) of ``name``: ``phi``, ``params.phi``, ``depth``, ``plan.depth``."""
    section, dot, bare = name.rpartition(".")
    catalogues = {"params": PARAMS, "plan": PLAN}
    if dot and section not in catalogues:
        raise SweepError(f"no setting block `{section}` (settings live in `params` or `plan`)")
    for block, catalogue in catalogues.items():
        if (not dot or section == block) and bare in catalogue:
            return block, catalogue[bare]
    close = difflib.get_close_matches(bare, [*PARAMS, *PLAN], n=1, cutoff=0.6)
    hint = f"; did you mean `{close[0]}`?" if close else ""
    known = f"params: {', '.join(PARAMS)}; plan: {', '.join(PLAN)}"
    raise SweepError(f"unknown parameter `{name}`{hint} ({known})")


def parse_parameter(text: str) -> Parameter:
    """``NAME=VALUES`` (``gamma=20,40,80`` or ``gamma=10:50:10``) as a `Parameter`.

    A range ``START:STOP[:STEP]`` includes STOP when the steps land on it (``10:50:10`` is
    10, 20, 30, 40, 50; STEP defaults to 1 and may be negative); it is computed in decimal
    so ``0.1:0.3:0.1`` gives 0.1, 0.2, 0.3 and not 0.30000000000000004.  Every value must be
    one the setting accepts (`SettingSpec.accepts`), and no value may appear twice.
    """
    name, sep, values_text = text.partition("=")
    name, values_text = name.strip(), values_text.strip()
    if not sep or not name:
        raise SweepError(f"--param expects NAME=VALUES, got `{text}`")
    section, spec = resolve_setting(name)
    if not values_text:
        raise SweepError(f"--param {spec.name}: no values")
    if ":" in values_text:
        values = _parse_range(spec, values_text)
    else:
        values = [parse_value(spec, item.strip()) for item in values_text.split(",")]
    seen: set = set()
    for value in values:
        if value in seen:
            raise SweepError(f"--param {spec.name}: the value {format_value(value)} is listed twice")
        seen.add(value)
    return Parameter(spec.name, section, spec, tuple(values))


def _parse_range(spec: SettingSpec, text: str) -> list:
    if spec.kind not in ("number", "integer"):
        raise SweepError(f"--param {spec.name}: a range needs a numeric setting, and {spec.name} is "
                         f"{spec.range_text()}")
    parts = text.split(":")
    if len(parts) not in (2, 3):
        raise SweepError(f"--param {spec.name}: a range is START:STOP or START:STOP:STEP, got `{text}`")
    try:
        start, stop, step = (Decimal(p.strip()) for p in (parts + ["1"])[:3])
    except InvalidOperation:
        raise SweepError(f"--param {spec.name}: `{text}` is not a range of numbers") from None
    if not all(d.is_finite() and math.isfinite(float(d)) for d in (start, stop, step)):
        raise SweepError(f"--param {spec.name}: `{text}` is not a range of finite numbers")
    if step == 0:
        raise SweepError(f"--param {spec.name}: the range `{text}` has step 0")
    count = int((stop - start) / step) + 1 if (stop - start) / step >= 0 else 0
    if count == 0:
        raise SweepError(f"--param {spec.name}: the range `{text}` is empty")
    if count > MAX_VALUES:
        raise SweepError(f"--param {spec.name}: the range `{text}` has {count} values (at most {MAX_VALUES})")
    return [_checked(spec, start + i * step, text) for i in range(count)]


def parse_value(spec: SettingSpec, text: str, swept: bool = True) -> Any:
    """One value of ``spec`` from ``text``, or SweepError saying why the setting does not
    accept it: prefixed ``--param NAME`` when ``swept``, bare for an option's own value
    (argparse names the option)."""
    prefix = f"--param {spec.name}: " if swept else ""
    if not text:
        raise SweepError(f"{prefix}an empty value")
    if spec.kind in ("word", "score"):
        if text not in spec.words:
            raise SweepError(f"{prefix}`{text}` is not {spec.range_text()}")
        return text
    if spec.kind == "bool":
        if text not in ("true", "false"):
            raise SweepError(f"{prefix}`{text}` is not {spec.range_text()}")
        return text == "true"
    try:
        number = Decimal(text)
    except InvalidOperation:
        raise SweepError(f"{prefix}`{text}` is not a number") from None
    return _checked(spec, number, text, swept)


def _checked(spec: SettingSpec, number: Decimal, text: str, swept: bool = True) -> float | int:
    if not number.is_finite() or not math.isfinite(float(number)):
        raise SweepError(f"{'--param ' + spec.name + ': ' if swept else ''}`{text}` is not a finite number")
    value = float(number)
    if spec.kind == "integer" and number == number.to_integral_value():
        value = int(number)
    if not spec.accepts(value):
        shown = f"--param {spec.name}={format_value(value)}: out of range" if swept else f"`{text}` is out of range"
        raise SweepError(f"{shown}, {spec.name} must be {spec.range_text()}")
    return value


def format_value(value: Any) -> str:
    """A value as the CSV, the table and the plot show it (``true``, ``20.0``, ``8``)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    return repr(value) if isinstance(value, float) else str(value)
