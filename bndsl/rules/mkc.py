"""Dialect `mkc`: the paper's formulas (Min, Kim & Cho; spec/semantics.md section 4).

Δ1 = φ per true precondition, Δ2 = γ·G per added goal and −δ·G per deleted goal (a goal
still wanted pushes away the behaviors that would undo it), and one link per active pair
whatever the number of shared sensors: predecessor 1, successor φ/γ, conflictor −δ/γ.
"""

from __future__ import annotations

from typing import Callable

from bndsl import ir
from bndsl.expressions import ieee_divide
from bndsl.linkplan import LinkPlan, pair_entries
from bndsl.rules.rule import Rule, Weights


def weights(plan: LinkPlan, params: ir.Params, rounded: Callable[[float], float] = float) -> Weights:
    """The weights of the paper's rule, the parameters and φ/γ, δ/γ rounded by ``rounded``
    to the precision the network runs in (`bndsl.reals`)."""
    phi, gamma, delta = rounded(params.phi), rounded(params.gamma), rounded(params.delta)
    n_enable = len(pair_entries(plan.enabling)[0])
    return Weights(
        pre=tuple(phi for row in plan.pre for _ in row),
        add_goal=tuple(gamma for row in plan.add_goals for _ in row),
        del_goal=tuple(delta for row in plan.del_goals for _ in row),
        backward=(1.0,) * n_enable,
        forward=(rounded(ieee_divide(phi, gamma)),) * n_enable,
        conflict=(rounded(ieee_divide(delta, gamma)),) * len(pair_entries(plan.conflicting)[0]),
    )


RULE = Rule(name="mkc", summary="the paper's rule (Min, Kim & Cho)", sensor_drive="count", pair_weight="once",
            conflict="linear", goal_loss="wanted", weights=weights, c_template="spread_mkc.c.j2", written_out=True)
