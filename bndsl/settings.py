"""The catalogue of `params { … }` and `plan { … }` settings: names, kinds, valid ranges.

Kept as data so that the checker, `spec/language.md` and the sweep tooling agree on one
list.  A setting is a number (optionally integral), a boolean, a word from a fixed set,
or — for the plan's ``score`` only — an expression over the inputs.

The numeric bounds are what keeps every accepted network finite in every engine
(spec/semantics.md, "Limits"): with the gains at most `MAX_GAIN` and γ at least
`MIN_GAMMA`, no spreading term can exceed about 1e25 times the number of behaviors, so no
engine ever meets an infinity or a NaN in the activations, whatever its order of
operations.  `max_rounds` and the plan's tree size are bounded by what the C backend holds
in its integer types and what a tick can afford.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

from bndsl import rules

MAX_GAIN = 1e6
"""Upper bound of φ, γ, δ and π."""

MIN_GAMMA = 1e-6
"""Lower bound of γ, the divisor of the internal links' φ/γ and δ/γ."""

MAX_ROUNDS = 10_000
"""Upper bound of `max_rounds`: a tick in which nothing can run costs this many rounds."""

MAX_PLAN_NODES = 2**63 - 1
"""Largest behavior search tree (its nodes at that breadth and depth, root included): the
generated planner states the bound as a C integer constant, and C99's widest integer
(`long long`) holds at most this."""

MAX_COUNT = 1_000_000
"""Largest count `init` (or an input) may give a state proposition: adds over two
thousand million ticks still fit a 32-bit C `int`."""


def number_text(value: float) -> str:
    """A number as messages show it: ``20``, ``0.9``, ``1e6``, ``1e-300``, and exactly
    (``2147483648``, not ``2.14748e9``) where six digits would not give it back."""
    if not math.isfinite(value):
        return str(value)
    if value == int(value) and abs(value) < 1e5:
        return str(int(value))
    forms = [repr(float(value)).removesuffix(".0")] + ([f"{value:g}"] if float(f"{value:g}") == value else [])
    forms = [re.sub(r"e([+-])0*(\d)", lambda m: f"e{'-' if m[1] == '-' else ''}{m[2]}", f) for f in forms]
    return min(forms, key=len)


@dataclass(frozen=True)
class SettingSpec:
    name: str
    kind: str                          # "number" | "integer" | "bool" | "word" | "score"
    default: object
    low: float | None = None           # inclusive lower bound unless low_open
    high: float | None = None          # inclusive upper bound unless high_open
    low_open: bool = False
    high_open: bool = False
    words: tuple[str, ...] = ()
    doc: str = ""

    def range_text(self) -> str:
        if self.kind == "word":
            return " or ".join(f"`{w}`" for w in self.words)
        if self.kind == "bool":
            return "`true` or `false`"
        parts = []
        if self.low is not None:
            parts.append(f"{'>' if self.low_open else '>='} {number_text(self.low)}")
        if self.high is not None:
            parts.append(f"{'<' if self.high_open else '<='} {number_text(self.high)}")
        noun = "an integer" if self.kind == "integer" else "a number"
        return noun + (" " + " and ".join(parts) if parts else "")

    def accepts(self, value: float) -> bool:
        if not math.isfinite(value):
            return False
        if self.kind == "integer" and value != int(value):
            return False
        if self.low is not None and (value < self.low or (self.low_open and value == self.low)):
            return False
        if self.high is not None and (value > self.high or (self.high_open and value == self.high)):
            return False
        return True


PARAMS = {
    s.name: s
    for s in (
        SettingSpec("phi", "number", 20.0, low=0, high=MAX_GAIN, doc="φ, sensor → behavior gain"),
        SettingSpec("gamma", "number", 70.0, low=MIN_GAMMA, high=MAX_GAIN,
                    doc="γ, goal → behavior gain (> 0: φ/γ and δ/γ scale the internal links)"),
        SettingSpec("delta", "number", 50.0, low=0, high=MAX_GAIN, doc="δ, conflictor and protected-goal gain"),
        SettingSpec("theta", "number", 45.0, low=0, low_open=True, doc="θ, initial activation threshold"),
        SettingSpec("pi", "number", 20.0, low=0, low_open=True, high=MAX_GAIN, doc="π, mean activation kept by the normalization"),
        SettingSpec("rule", "word", rules.DEFAULT, words=rules.NAMES, doc="spreading dialect"),
        SettingSpec("max_rounds", "integer", 100, low=1, high=MAX_ROUNDS, doc="spreading rounds per tick before giving up"),
        SettingSpec("theta_decay", "number", 0.9, low=0, high=1, low_open=True, high_open=True,
                    doc="factor applied to θ after a round without candidates"),
        SettingSpec("reset_theta", "bool", True, doc="θ returns to its initial value after a selection"),
        SettingSpec("reset_winner", "bool", True, doc="the winner's activation is set to 0 after a selection"),
        SettingSpec("state", "word", "counts", words=("counts", "strips"),
                    doc="state propositions count adds and deletes (`counts`), or add sets true and "
                        "delete sets false (`strips`)"),
        SettingSpec("beta", "number", 0.5, low=0, high=1, high_open=True,
                    doc="ebn: β, share of the previous activation kept each round"),
        SettingSpec("theta_reduction", "number", 0.1, low=0, high=1,
                    doc="ebn: what a requested, unserved resource's threshold loses per round"),
        SettingSpec("order", "word", "synchronous", words=("synchronous", "sequential"),
                    doc="ebn: per-goal activations read from the previous round, or in declaration order"),
        SettingSpec("concurrent", "bool", True, doc="ebn: several behaviors may run in one round"),
        SettingSpec("transfer", "bool", False, doc="ebn: spread through σ(a) = 1/(1 + exp(gain·(sigma − a)))"),
        SettingSpec("sigma", "number", 0.55, low=0, high=1, doc="ebn: the transfer function's midpoint"),
        SettingSpec("gain", "number", 5.0, low=0, high=100, doc="ebn: the transfer function's steepness"),
    )
}

EBN_GAIN_LIMIT = 1.0
"""Under `ebn`, γ and δ are at most 1: every per-goal activation then stays within
[-1, 1] (a link passes on at most its gain times one), and with β < 1 the activation
within G / (1 − β) (spec/semantics.md section 14)."""

PLAN = {
    s.name: s
    for s in (
        SettingSpec("breadth", "integer", 2, low=1, high=16, doc="candidates kept per level (B.COUNT)"),
        SettingSpec("depth", "integer", 8, low=1, high=32, doc="levels of the behavior search tree (L.LEVEL)"),
        SettingSpec("score", "score", None, words=("paper", "default"),
                    doc="leaf score: an expression over the inputs, `paper` or `default`"),
        SettingSpec("execute", "word", "sequence", words=("sequence", "first"),
                    doc="run the whole planned path, or only its first step before replanning"),
        SettingSpec("transpositions", "bool", True, doc="expand states reached twice in one tree only once"),
        SettingSpec("budget", "integer", 0, low=0, high=10_000_000,
                    doc="0: the fixed-depth tree; N: best-first search over the same tree, at most N "
                        "expansions per decision, duplicates detected on the world model's state"),
    )
}


def plan_nodes(breadth: int, depth: int) -> int:
    """The most nodes a search tree of ``breadth`` and ``depth`` can hold (root included)."""
    return sum(breadth ** level for level in range(depth + 1))
