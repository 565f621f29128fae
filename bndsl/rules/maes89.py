"""Dialect `maes89`: Maes, "How to do the right thing" (1989; spec/semantics.md section 5).

Every input is divided by the number of behaviors sharing the proposition and by the size
of the receiving list: Δ1 = φ/#M(s)/#c(b) per true precondition, Δ2 = γ·G/#A(g)/#a(b) per
added goal minus δ·(1 − G)/#U(g)/#d(b) per deleted goal (achieved goals are protected);
backward 1/#A(x)/#a(adder) and forward (φ/γ)/#M(x)/#c(holder) per shared false sensor, and
a conflictor takes (δ/γ)/#U(x)/#d(deleter) per shared true sensor, capped at what the
deleter has, and only the stronger of two mutual conflictors takes.
"""

from __future__ import annotations

from typing import Callable

from bndsl import ir
from bndsl.expressions import ieee_divide
from bndsl.linkplan import LinkPlan
from bndsl.rules.rule import Rule, Weights


def weights(plan: LinkPlan, params: ir.Params, rounded: Callable[[float], float] = float) -> Weights:
    """Maes's divisors folded into one weight per entry, each a chain of IEEE divisions
    in the order written above, so every engine uses the same bits; ``rounded`` rounds
    the parameters and every quotient to the precision the network runs in (`bndsl.reals`)."""
    phi, gamma, delta = rounded(params.phi), rounded(params.gamma), rounded(params.delta)

    def div(a: float, b: float) -> float:
        return rounded(ieee_divide(a, b))

    ratio, loss_ratio = div(phi, gamma), div(delta, gamma)
    return Weights(
        pre=tuple(div(div(phi, plan.needers[s]), plan.pre_size[k]) for k, row in enumerate(plan.pre) for s in row),
        add_goal=tuple(div(div(gamma, plan.goal_adders[g]), plan.add_size[k])
                       for k, row in enumerate(plan.add_goals) for g in row),
        del_goal=tuple(div(div(delta, plan.goal_deleters[g]), plan.del_size[k])
                       for k, row in enumerate(plan.del_goals) for g in row),
        backward=tuple(div(div(1.0, plan.adders[x]), plan.add_size[p.other]) for p in plan.enabling for x in p.shared),
        forward=tuple(div(div(ratio, plan.needers[x]), plan.pre_size[p.holder]) for p in plan.enabling for x in p.shared),
        conflict=tuple(div(div(loss_ratio, plan.deleters[x]), plan.del_size[p.other])
                       for p in plan.conflicting for x in p.shared),
    )


RULE = Rule(name="maes89", summary="Maes's original rule (1989)", sensor_drive="weighted", pair_weight="per_sensor",
            conflict="stronger_takes", goal_loss="achieved", weights=weights, c_template="spread_maes89.c.j2")
