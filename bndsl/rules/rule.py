"""What a spreading rule states: the kinds of its terms and the weights of its links.

Every engine (the numpy loop and generated kernels in `bndsl.runtime`, the C templates)
implements each *kind* of term once and takes the weights from the rule, so a rule is
data: a `Rule` naming its kinds, and a function computing its weights from the link plan
(`bndsl.linkplan`) and the parameters, once for every engine.  The order of every sum is
spec/semantics.md section 3's, whatever the rule.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from bndsl import ir, reals
from bndsl.linkplan import LinkPlan


@dataclass(frozen=True)
class Weights:
    """A rule's weights in the link plan's entry order (`linkplan.entries`,
    `linkplan.pair_entries`): one per precondition entry (Δ1 of a true precondition),
    per added and per deleted goal entry (Δ2), and per shared sensor of each enabling
    pair (backward: holder into adder; forward: adder into holder) and conflicting pair
    (what the holder takes from the deleter)."""

    pre: tuple[float, ...]
    add_goal: tuple[float, ...]
    del_goal: tuple[float, ...]
    backward: tuple[float, ...]
    forward: tuple[float, ...]
    conflict: tuple[float, ...]


@dataclass(frozen=True)
class Rule:
    """A spreading dialect.

    ``sensor_drive``: ``"count"`` (Δ1 = φ · the number of true preconditions) or
    ``"weighted"`` (the sum of the true preconditions' weights).
    ``pair_weight``: ``"once"`` (an active pair's link has its first shared sensor's
    weight, however many it shares: the weights of one kind are then all equal) or
    ``"per_sensor"`` (the sum of the weights of its shared sensors that count).
    ``conflict``: ``"linear"`` (a conflictor link adds −weight · a(holder)) or
    ``"stronger_takes"`` (the deleter loses min(a(holder) · weight, a(deleter)), nothing
    when the link is mutual and the holder is weaker beyond the tie tolerance).
    ``goal_loss``: ``"wanted"`` (a deleted goal adds −weight · G in the one sum with the
    gains) or ``"achieved"`` (Δ2 = (Σ gains) − (Σ weight · (1 − G)): protected goals).
    ``c_template``: the template holding the rule's C drive and Δ3.
    ``written_out``: small networks may get the C drive and loop written out.
    ``weights`` may take ``rounded=`` (a rounding to float, `bndsl.reals`) to run in float.
    """

    name: str
    summary: str
    sensor_drive: str
    pair_weight: str
    conflict: str
    goal_loss: str
    weights: Callable[[LinkPlan, ir.Params], Weights]
    c_template: str
    written_out: bool = False
    engine: str = "threshold"
    """The tick it runs: the threshold loop of spec/semantics.md section 2."""

    def weights_in(self, plan: LinkPlan, params: ir.Params, real: str) -> Weights:
        """The weights in precision ``real`` (`bndsl.reals`): a rule's ``weights`` takes a
        ``rounded`` function for float and computes every quotient in that precision."""
        if real == reals.DOUBLE:
            return self.weights(plan, params)
        return self.weights(plan, params, rounded=reals.rounding(real))
