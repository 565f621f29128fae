"""The catalogue of `params { … }` and `plan { … }` settings: names, kinds, valid ranges.

Kept as data so that the checker, `spec/language.md` and the sweep tooling agree on one
list.  A setting is a number (optionally integral), a boolean, a word from a fixed set,
or — for the plan's ``score`` only — an expression over the inputs.
"""

from __future__ import annotations

from dataclasses import dataclass

from bndsl import rules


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
            parts.append(f"{'>' if self.low_open else '>='} {self.low:g}")
        if self.high is not None:
            parts.append(f"{'<' if self.high_open else '<='} {self.high:g}")
        noun = "an integer" if self.kind == "integer" else "a number"
        return noun + (" " + " and ".join(parts) if parts else "")

    def accepts(self, value: float) -> bool:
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
        SettingSpec("phi", "number", 20.0, low=0, doc="φ, sensor → behavior gain"),
        SettingSpec("gamma", "number", 70.0, low=0, low_open=True,
                    doc="γ, goal → behavior gain (> 0: φ/γ and δ/γ scale the internal links)"),
        SettingSpec("delta", "number", 50.0, low=0, doc="δ, conflictor and protected-goal gain"),
        SettingSpec("theta", "number", 45.0, low=0, low_open=True, doc="θ, initial activation threshold"),
        SettingSpec("pi", "number", 20.0, low=0, low_open=True, doc="π, mean activation kept by the normalization"),
        SettingSpec("rule", "word", rules.DEFAULT, words=rules.NAMES, doc="spreading dialect"),
        SettingSpec("max_rounds", "integer", 100, low=1, doc="spreading rounds per tick before giving up"),
        SettingSpec("theta_decay", "number", 0.9, low=0, high=1, low_open=True, high_open=True,
                    doc="factor applied to θ after a round without candidates"),
        SettingSpec("reset_theta", "bool", True, doc="θ returns to its initial value after a selection"),
        SettingSpec("reset_winner", "bool", True, doc="the winner's activation is set to 0 after a selection"),
        SettingSpec("state", "word", "counts", words=("counts", "strips"),
                    doc="state propositions count adds and deletes (`counts`), or add sets true and "
                        "delete sets false (`strips`)"),
    )
}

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
