"""The abstract syntax tree: what the source says, before any name is resolved.

Frozen dataclasses with a `Span` on every node.  Spans are excluded from equality
(``compare=False``) so that ``parse(format(x)) == parse(x)`` compares meaning, not layout.
The parser is the only producer; the checker and the formatter are the consumers.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Union

from bndsl.diagnostics import NO_SPAN, Span


def _span() -> Span:
    return field(default=NO_SPAN, compare=False, repr=False)


# --- expressions -------------------------------------------------------------------------


@dataclass(frozen=True)
class Number:
    value: float
    span: Span = _span()
    text: str = field(default="", compare=False, repr=False)   # as written, for `bnc fmt`


@dataclass(frozen=True)
class Boolean:
    value: bool
    span: Span = _span()


@dataclass(frozen=True)
class Name:
    id: str
    span: Span = _span()


@dataclass(frozen=True)
class Index:
    base: Name
    index: "Expr"
    span: Span = _span()


@dataclass(frozen=True)
class Call:
    func: Name
    args: tuple["Expr", ...]
    span: Span = _span()


@dataclass(frozen=True)
class Unary:
    op: str                      # "-" or "not"
    operand: "Expr"
    span: Span = _span()


@dataclass(frozen=True)
class Binary:
    op: str
    left: "Expr"
    right: "Expr"
    span: Span = _span()


@dataclass(frozen=True)
class IfElse:
    cond: "Expr"
    then: "Expr"
    otherwise: "Expr"
    span: Span = _span()


Expr = Union[Number, Boolean, Name, Index, Call, Unary, Binary, IfElse]


# --- declarations ------------------------------------------------------------------------


@dataclass(frozen=True)
class NetworkDecl:
    name: Name
    span: Span = _span()


@dataclass(frozen=True)
class Setting:
    name: Name
    value: Expr
    span: Span = _span()


@dataclass(frozen=True)
class ParamsBlock:
    settings: tuple[Setting, ...]
    span: Span = _span()


@dataclass(frozen=True)
class PlanBlock:
    settings: tuple[Setting, ...]
    span: Span = _span()


@dataclass(frozen=True)
class InputDecl:
    name: Name
    size: int | None
    type_name: Name
    span: Span = _span()
    size_span: Span = _span()


@dataclass(frozen=True)
class OutputDecl:
    name: Name
    type_name: Name
    default: Expr
    span: Span = _span()
    resource: Name | None = None
    """``uses NAME``: the resource whose holders alone may write the output (rule ebn)."""


@dataclass(frozen=True)
class ConstDecl:
    name: Name
    value: Expr
    span: Span = _span()


@dataclass(frozen=True)
class SensorDecl:
    name: Name
    expr: Expr | None
    span: Span = _span()
    type_name: Name | None = None
    """``: bool`` or ``: truth`` (a real in [0, 1], rule ebn); None is ``bool``."""


@dataclass(frozen=True)
class GoalDecl:
    name: Name
    expr: Expr | None
    span: Span = _span()
    permanent: bool = False
    importance: Expr | None = None
    relevance: Expr | None = None
    negated: bool = False
    """``goal not NAME``: the goal of making sensor NAME false (rule ebn)."""


@dataclass(frozen=True)
class ResourceDecl:
    """``resource NAME = UNITS``: units behaviors claim to run at once (rule ebn)."""

    name: Name
    units: Expr
    span: Span = _span()


@dataclass(frozen=True)
class EffectOptions:
    """An add or delete entry's expected probability and the sensor grading it (rule ebn)."""

    prob: Expr | None = None
    degree: Name | None = None


@dataclass(frozen=True)
class Use:
    """``uses NAME [* UNITS]`` entry: ``units`` None means one unit."""

    name: Name
    units: Expr | None = None
    span: Span = _span()


@dataclass(frozen=True)
class InitEntry:
    name: Name
    count: int
    span: Span = _span()


@dataclass(frozen=True)
class InitBlock:
    entries: tuple[InitEntry, ...]
    span: Span = _span()


@dataclass(frozen=True)
class Assignment:
    target: Name
    value: Expr
    span: Span = _span()


@dataclass(frozen=True)
class Clause:
    """One ``pre``/``add``/``del`` list (``names``) or a ``do`` block (``assignments``)."""

    kind: str                    # "pre" | "add" | "del" | "do" | "uses"
    names: tuple[Name, ...] = ()
    assignments: tuple[Assignment, ...] = ()
    span: Span = _span()
    options: tuple[EffectOptions | None, ...] = ()
    """Per name of an add/del list, its `EffectOptions` (None: none given); empty otherwise."""
    uses: tuple[Use, ...] = ()
    """The entries of a ``uses`` clause."""
    negated: tuple[bool, ...] = ()
    """Per name of a ``pre`` list, whether it is written ``not NAME``; empty when none is."""


@dataclass(frozen=True)
class BehaviorDecl:
    name: Name
    clauses: tuple[Clause, ...]
    span: Span = _span()


Item = Union[
    NetworkDecl, ParamsBlock, PlanBlock, InputDecl, OutputDecl, ConstDecl,
    SensorDecl, GoalDecl, InitBlock, BehaviorDecl, ResourceDecl,
]


@dataclass(frozen=True)
class Program:
    items: tuple[Item, ...]
    broken_names: frozenset[str] = field(default=frozenset(), compare=False, repr=False)
    """Names declared by declarations that failed to parse (the checker ignores them)."""
    complete: bool = field(default=True, compare=False, repr=False)
    """False when some declaration failed to parse: usage warnings would be misleading."""


BROKEN_NETWORK = "<network>"
BROKEN_PARAMS = "<params>"
"""In `Program.broken_names` when a `params` block failed to parse (its rule is unknown)."""
"""In `Program.broken_names` when the `network` declaration itself failed to parse."""
