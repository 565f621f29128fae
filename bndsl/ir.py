"""The Network IR: the checked, resolved, index-based form of a `.bn` program.

The checker (`bndsl.checker`) is the only producer of these objects; the interpreter
(`runtime`), the code generator (`bndsl.codegen`) and the exporters only read them.
Everything is plain frozen data: names are resolved to indices into the network's
tuples, every expression node carries its type, and constants are folded, so that a
consumer never needs the symbol table or the AST again.

Indices are declaration order: ``sensors[i]`` is proposition *i*, ``goals[j]`` goal *j*,
``behaviors[k]`` behavior *k*.  Earlier-declared wins ties, so declaration order is part
of the meaning and is kept exactly.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Union

BOOL = "bool"
REAL = "real"


@dataclass(frozen=True)
class ValueType:
    """A value's type: ``bool`` or ``real``, scalar (``size is None``) or a fixed-size array."""

    base: str
    size: int | None = None

    @property
    def is_array(self) -> bool:
        return self.size is not None

    def element(self) -> "ValueType":
        return ValueType(self.base)

    def __str__(self) -> str:
        return self.base if self.size is None else f"{self.base}[{self.size}]"


BOOL_T = ValueType(BOOL)
REAL_T = ValueType(REAL)


# --- typed expressions -------------------------------------------------------------------


@dataclass(frozen=True)
class Const:
    """A folded constant: a float for ``real``, a bool for ``bool``."""

    value: float | bool
    type: ValueType


@dataclass(frozen=True)
class InputRef:
    """The whole input ``inputs[index]`` (scalar, or an array passed to min/max/sum/any/all)."""

    index: int
    type: ValueType


@dataclass(frozen=True)
class InputElem:
    """One element ``inputs[index][element]`` of an array input; ``element`` is in range."""

    index: int
    element: int
    type: ValueType


@dataclass(frozen=True)
class SensorRef:
    """The truth value of sensor ``index`` in the current tick (state or computed)."""

    index: int
    type: ValueType = BOOL_T


@dataclass(frozen=True)
class Unary:
    """``op`` is ``"-"`` (real negation) or ``"not"``."""

    op: str
    operand: "Expr"
    type: ValueType


@dataclass(frozen=True)
class Binary:
    """``op`` is one of ``+ - * / < <= > >= == != and or``.

    Arithmetic is IEEE-754 double: ``x / 0`` is ±inf or nan, never an error.
    ``and``/``or`` evaluate both sides (expressions have no side effects).
    """

    op: str
    left: "Expr"
    right: "Expr"
    type: ValueType


@dataclass(frozen=True)
class IfElse:
    cond: "Expr"
    then: "Expr"
    otherwise: "Expr"
    type: ValueType


@dataclass(frozen=True)
class Call:
    """A builtin: ``min max sum`` (real), ``any all`` (bool) over one array or several
    scalars, and ``abs`` of one real.  ``args`` is either a single array-typed
    expression or one or more scalar expressions."""

    func: str
    args: tuple["Expr", ...]
    type: ValueType


Expr = Union[Const, InputRef, InputElem, SensorRef, Unary, Binary, IfElse, Call]

BUILTINS = ("min", "max", "sum", "abs", "any", "all")
ARITHMETIC_OPS = ("+", "-", "*", "/")
COMPARISON_OPS = ("<", "<=", ">", ">=", "==", "!=")
LOGICAL_OPS = ("and", "or")


# --- declarations ------------------------------------------------------------------------


@dataclass(frozen=True)
class Input:
    name: str
    type: ValueType


@dataclass(frozen=True)
class Output:
    name: str
    type: ValueType          # always scalar
    default: float | bool
    resource: int | None = None
    """``uses NAME`` (rule ebn): only behaviors holding this resource write the output."""


@dataclass(frozen=True)
class Sensor:
    """A proposition.  With an ``expr`` it is computed from the inputs every tick; without
    one it is a *state proposition* whose count is held by the host or a symbolic world
    (true while the count is positive)."""

    name: str
    expr: Expr | None
    truth: bool = False
    """``: truth`` (rule ebn): the value is a real in [0, 1] (the expression clipped like
    a goal), read as a real by expressions; otherwise a bool (truth 0 or 1)."""

    @property
    def is_state(self) -> bool:
        return self.expr is None


@dataclass(frozen=True)
class Goal:
    """A goal.  Its activation is ``expr`` clipped to [0, 1] (bool as 1/0, nan as 0), or,
    when ``sensor`` is set (``goal NAME`` naming a sensor), 1 while that sensor is false
    and 0 once it is true.  Exactly one of ``expr`` and ``sensor`` is set.

    A ``permanent`` goal (Maes's permanent goals; only a goal naming a sensor) keeps its
    activation 1 as a *drive* after it is achieved: it goes on feeding the behaviors that
    add it, while its value (0 once achieved) still says whether it is achieved."""

    name: str
    expr: Expr | None
    sensor: int | None
    permanent: bool = False
    importance: float = 1.0
    """ι (rule ebn): the goal's static importance in [0, 1]."""
    relevance: Expr | None = None
    """r (rule ebn): a truth (real clipped to [0, 1], or a bool); None is always 1."""
    negated: bool = False
    """``goal not SENSOR`` (rule ebn): the goal of making ``sensor`` false, whose condition
    has truth 1 − τ; its activation is then 1 − (1 − τ).  Behaviors deleting the sensor
    list it in their add goals, behaviors adding it in their delete goals."""


@dataclass(frozen=True)
class Resource:
    """``resource NAME = UNITS`` (rule ebn): units the running behaviors share in a tick."""

    name: str
    units: int


@dataclass(frozen=True)
class Effect:
    """One add (``adds``) or delete entry of a behavior with its expected probability and
    the sensor whose truth grades it (rule ebn: ex = prob · τ(degree), τ = 1 without one).
    ``sensor`` and ``goal`` are what the entry names (both for a goal naming a sensor)."""

    adds: bool
    sensor: int | None
    goal: int | None
    prob: float = 1.0
    degree: int | None = None


@dataclass(frozen=True)
class Assign:
    output: int
    expr: Expr


@dataclass(frozen=True)
class Behavior:
    """A competence module.  ``pre`` are sensor indices; the add and delete lists are
    split into the sensors and the goals they name.  Naming a sensor that a
    ``goal NAME`` targets puts it in both lists, which is what makes such a goal
    reachable through the sensor."""

    name: str
    pre: tuple[int, ...]
    add_sensors: tuple[int, ...]
    del_sensors: tuple[int, ...]
    add_goals: tuple[int, ...]
    del_goals: tuple[int, ...]
    actions: tuple[Assign, ...]
    effects: tuple[Effect, ...] = ()
    """Every add and delete entry with its probability and degree, in list order (the
    lists above name the same entries; rule ebn reads these)."""
    uses: tuple[tuple[int, int], ...] = ()
    """(resource, units) per ``uses`` entry, ascending by resource (rule ebn)."""
    pre_negated: tuple[int, ...] = ()
    """The sensors of ``pre`` written ``not NAME`` (rule ebn): each such precondition has
    truth 1 − τ, and the behaviors deleting the sensor are the ones that make it true."""


@dataclass(frozen=True)
class Params:
    """Spreading parameters (`spec/design.md` section 3; `spec/semantics.md`).

    φ (``phi``) sensor → behavior gain, γ (``gamma``) goal → behavior gain, δ (``delta``)
    conflictor / protected-goal gain, θ (``theta``) initial threshold, π (``pi``) mean
    activation level kept by the normalization.
    """

    phi: float = 20.0
    gamma: float = 70.0
    delta: float = 50.0
    theta: float = 45.0
    pi: float = 20.0
    rule: str = "mkc"
    max_rounds: int = 100
    theta_decay: float = 0.9
    reset_theta: bool = True
    reset_winner: bool = True
    state: str = "counts"
    """How effects change state propositions: ``counts`` (add +1, delete -1 floored at 0,
    Maes's two hands) or ``strips`` (add sets the count to 1, delete to 0)."""
    beta: float = 0.5
    """β (rule ebn): the share of the previous activation a behavior keeps each round."""
    theta_reduction: float = 0.1
    """Rule ebn: what a resource's threshold loses after a round it was requested unserved."""
    order: str = "synchronous"
    """Rule ebn: ``synchronous`` (every behavior reads the previous round's per-goal
    activations) or ``sequential`` (declaration order, each reading those already updated)."""
    concurrent: bool = True
    """Rule ebn: several behaviors may run in one round when their resources allow."""
    transfer: bool = False
    """Rule ebn: spread σ(a) = 1/(1 + exp(gain · (sigma − a))) instead of a itself."""
    sigma: float = 0.55
    gain: float = 5.0


@dataclass(frozen=True)
class Plan:
    """The behavior-search-tree settings.  ``score`` is an expression over the inputs,
    ``"paper"`` (f_goal + a_max), or ``None`` for the default lexicographic score."""

    breadth: int = 2
    depth: int = 8
    score: Expr | str | None = None
    execute: str = "sequence"
    transpositions: bool = True
    budget: int = 0
    """0: the fixed-depth tree; N > 0: best-first search of at most N expansions."""


@dataclass(frozen=True)
class Network:
    name: str
    source: str                         # the file name the network was checked from
    params: Params
    plan: Plan | None
    inputs: tuple[Input, ...]
    outputs: tuple[Output, ...]
    sensors: tuple[Sensor, ...]
    goals: tuple[Goal, ...]
    behaviors: tuple[Behavior, ...]
    init: tuple[int, ...]               # initial count of every sensor (0 unless in `init`)
    sensor_order: tuple[int, ...]
    """Computed sensors in an order where each is evaluated after the sensors it reads:
    computed once, by the checker (a hand-built IR states it), and required, so no
    consumer derives its own."""
    resources: tuple[Resource, ...] = ()

    def sensor_index(self, name: str) -> int:
        return next(i for i, s in enumerate(self.sensors) if s.name == name)

    def goal_index(self, name: str) -> int:
        return next(i for i, g in enumerate(self.goals) if g.name == name)

    def behavior_index(self, name: str) -> int:
        return next(i for i, b in enumerate(self.behaviors) if b.name == name)
