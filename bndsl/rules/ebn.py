"""Dialect `ebn`: Dorer's Extended Behavior Networks (spec/semantics.md section 14).

Not a set of weights over the threshold loop: truths are reals in [0, 1], each behavior
keeps one activation per goal, and behaviors run together when the resources they use
allow, so a tick has its own engine (`bndsl.runtime.ebn`) and its own C template.  The
rule states what the checker and the engines share: the parameter defaults of Dorer's
implementation, and which settings belong to this rule only.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

DEFAULTS: Mapping[str, object] = {"gamma": 0.8, "delta": 0.7, "theta": 0.8, "max_rounds": 10}
"""Dorer's defaults where the shared settings' defaults are the paper's: γ 0.8, δ 0.7,
θ 0.8, and at most 10 spread-and-perform rounds per decision."""

OWN_SETTINGS = ("beta", "theta_reduction", "order", "concurrent", "transfer", "sigma", "gain")
"""Settings that mean something under `ebn` only."""

UNUSED_SETTINGS = ("phi", "pi", "theta_decay", "reset_theta", "reset_winner")
"""Settings of the threshold-loop rules that `ebn` has no use for."""

EXECUTION_FLOOR = 0.01
"""A behavior whose executability × activation is below this never runs (Dorer's 0.01)."""

THRESHOLD_FLOOR = 1e-5
"""A resource's threshold is never lowered below this."""


@dataclass(frozen=True)
class ResourceRule:
    """A rule with its own tick (continuous truths, per-goal activations, resources)."""

    name: str
    summary: str
    c_template: str
    defaults: Mapping[str, object] = field(default_factory=dict)
    own_settings: tuple[str, ...] = ()
    unused_settings: tuple[str, ...] = ()
    written_out: bool = False
    engine: str = "ebn"
    engines: tuple[str, ...] = ("numpy", "compiled", "general")
    """The engine variants that run this rule: the numpy engine and the written-out
    Python round, and the generated C loops over flat link tables (`general`; the
    written-out C loop of the threshold rules has no ebn form)."""


RULE = ResourceRule(name="ebn", summary="Dorer's extended behavior networks", c_template="spread_ebn.c.j2",
                    defaults=DEFAULTS, own_settings=OWN_SETTINGS, unused_settings=UNUSED_SETTINGS)
