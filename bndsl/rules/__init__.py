"""The registry of spreading rules (dialects): the one place that lists them.

Each rule is one module stating its kinds of terms and its weights (`bndsl.rules.rule`);
the checker's `rule = ...` setting, `--rule` choices, the engines and the C templates all
take the names and the rules from here.  Adding a rule: its module, an entry below, its C
template if it needs new C, a conformance case and its section of spec/semantics.md.
"""

from __future__ import annotations

from bndsl.rules import maes89, mkc
from bndsl.rules.rule import Rule, Weights

RULES: dict[str, Rule] = {rule.name: rule for rule in (mkc.RULE, maes89.RULE)}
NAMES: tuple[str, ...] = tuple(RULES)
DEFAULT = "mkc"

__all__ = ["RULES", "NAMES", "DEFAULT", "Rule", "Weights", "get"]


def get(name: str | None) -> Rule:
    """The rule called ``name`` (None: the default); ValueError for an unknown name."""
    try:
        return RULES[name or DEFAULT]
    except KeyError:
        raise ValueError(f"unknown rule `{name}` (expected one of {', '.join(NAMES)})") from None
