"""The registry of spreading rules (dialects): the one place that lists them.

Each rule is one module stating its kinds of terms and its weights (`bndsl.rules.rule`);
the checker's `rule = ...` setting, `--rule` choices, the engines and the C templates all
take the names and the rules from here.  `ebn` is a rule of another shape (`ResourceRule`):
its tick has an engine of its own.  Adding a rule: its module, an entry below, its C
template if it needs new C, a conformance case and its section of spec/semantics.md.
"""

from __future__ import annotations

from bndsl.rules import ebn, maes89, mkc
from bndsl.rules.ebn import ResourceRule
from bndsl.rules.rule import Rule, Weights

RULES: dict[str, Rule | ResourceRule] = {rule.name: rule for rule in (mkc.RULE, maes89.RULE, ebn.RULE)}
NAMES: tuple[str, ...] = tuple(RULES)
DEFAULT = "mkc"

__all__ = ["RULES", "NAMES", "DEFAULT", "Rule", "ResourceRule", "Weights", "get", "is_ebn", "check_override", "same_kind"]


def get(name: str | None) -> Rule | ResourceRule:
    """The rule called ``name`` (None: the default); ValueError for an unknown name."""
    try:
        return RULES[name or DEFAULT]
    except KeyError:
        raise ValueError(f"unknown rule `{name}` (expected one of {', '.join(NAMES)})") from None


def is_ebn(name: str | None) -> bool:
    """Whether rule ``name`` (None: the default) runs the resource tick of `ebn`."""
    return get(name).engine == "ebn"


def check_override(network_rule: str, rule: str | None) -> None:
    """ValueError when ``rule`` (a `--rule` override; None: none) cannot run a network
    written for ``network_rule``: `ebn` networks and the others have different settings
    and constructs, so only rules of the same kind replace each other."""
    if rule is not None and is_ebn(rule) != is_ebn(network_rule):
        raise ValueError(f"rule `{rule}` cannot run a network written for rule `{network_rule}` "
                         "(ebn networks have their own settings and constructs)")


def same_kind(rule: str | None) -> tuple[str, ...]:
    """The rules that can run a network written for ``rule`` (itself included), in
    registry order: the threshold-loop rules replace one another, `ebn` stands alone."""
    return tuple(name for name in NAMES if is_ebn(name) == is_ebn(rule))
