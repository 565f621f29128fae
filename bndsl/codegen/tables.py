"""The constant tables a generated network spreads activation over.

Lists are stored CSR-style: ``X_start[k] .. X_start[k+1]`` indexes into ``X`` for row *k*.
Everything in them comes from the link plan (`bndsl.linkplan`: lists, enabling and
conflicting pairs with their shared sensors, in (holder, other) order) and the rule's
weights (`bndsl.rules`), so the C spreads over exactly the interpreter's links; which pairs
are *active* depends on their sensors' truth in a tick, which the generated code tests.
"""

from __future__ import annotations

from bndsl import ir, linkplan, reals
from bndsl.codegen.layout import Table, index_ctype
from bndsl.codegen.numbers import c_real
from bndsl.linkplan import LinkPlan, Pair
from bndsl.rules import Rule


def csr(prefix: str, name: str, rows, value_limit: int, comment: str) -> list[Table]:
    """Two tables, ``name_start`` (len(rows)+1 offsets) and ``name`` (the values)."""
    starts, values = linkplan.csr(rows)
    return [
        Table(index_ctype(starts[-1]), f"{prefix}_{name}_start", tuple(map(str, starts)), f"{comment}: row offsets"),
        Table(index_ctype(max(value_limit - 1, 0)), f"{prefix}_{name}", tuple(map(str, values)), comment),
    ]


def pair_behavior_tables(prefix: str, name: str, found: tuple[Pair, ...], nb: int, comment: str) -> list[Table]:
    """The two behaviors of each pair: its precondition holder and the other one."""
    bt = index_ctype(max(nb - 1, 0))
    return [
        Table(bt, f"{prefix}_{name}_holder", tuple(str(p.holder) for p in found), f"{comment}: precondition holder"),
        Table(bt, f"{prefix}_{name}_other", tuple(str(p.other) for p in found), f"{comment}: the other behavior"),
    ]


def pair_tables(prefix: str, name: str, found: tuple[Pair, ...], nb: int, ns: int, comment: str) -> list[Table]:
    """Holder, other and shared sensors per pair; besides the CSR of all shared sensors, each
    pair's first one directly and the (few) pairs sharing more, so that the per-tick pass
    over the pairs reads one sensor index per pair and tests the rest only where they are."""
    return [
        *pair_behavior_tables(prefix, name, found, nb, comment),
        Table(index_ctype(max(ns - 1, 0)), f"{prefix}_{name}_first", tuple(str(p.shared[0]) for p in found),
              f"{comment}: the first shared sensor"),
        *(several_sensors(prefix, name, found, ns, comment) if has_several(found) else []),
    ]


def several_sensors(prefix: str, name: str, found: tuple[Pair, ...], ns: int, comment: str) -> list[Table]:
    """For networks where some pair shares several sensors: those pairs (ascending, then the
    pair count as a sentinel) and every pair's shared sensors, CSR."""
    multi = [k for k, p in enumerate(found) if len(p.shared) > 1]
    return [
        Table(index_ctype(len(found)), f"{prefix}_{name}_multi", tuple(map(str, multi + [len(found)])),
              f"{comment}: those sharing several sensors, ascending, then N (a sentinel)"),
        *csr(prefix, f"{name}_sensor", [p.shared for p in found], ns, f"{comment}: shared sensors"),
    ]


def has_several(found: tuple[Pair, ...]) -> bool:
    return any(len(p.shared) > 1 for p in found)


def reals_table(prefix: str, name: str, values, comment: str, real: str = reals.DOUBLE) -> Table:
    """A table of `real` values in precision ``real`` (`bndsl.reals`)."""
    return Table(reals.C_TYPES[real], f"{prefix}_{name}", tuple(c_real(v, real) for v in values), comment)


def written_out_tables(plan: LinkPlan, prefix: str) -> list[Table]:
    """The tables of a written-out drive and loop, which spell the lists out in code and
    still index the pairs' behaviors."""
    nb = plan.n_behaviors
    return [*pair_behavior_tables(prefix, "enable", plan.enabling, nb, "enabling pairs"),
            *pair_behavior_tables(prefix, "conflict", plan.conflicting, nb, "conflicting pairs")]


def spreading_tables(plan: LinkPlan, prefix: str) -> list[Table]:
    """The constant tables of the link structure every rule spreads over."""
    nb, ns, ng = plan.n_behaviors, plan.n_sensors, plan.n_goals
    goal_behaviors = plan.goal_behaviors
    return [
        *csr(prefix, "pre", plan.pre, ns, "preconditions"),
        # goal lists only where some behavior has one: the code reading them is left out too
        *(csr(prefix, "add_goal", plan.add_goals, ng, "goals in add lists") if any(plan.add_goals) else []),
        *(csr(prefix, "del_goal", plan.del_goals, ng, "goals in delete lists") if any(plan.del_goals) else []),
        *([Table(index_ctype(max(nb - 1, 0)), f"{prefix}_goal_behavior", tuple(map(str, goal_behaviors)),
                 "the behaviors with a goal in their add or delete list, ascending")]
          if goal_behaviors else []),
        *pair_tables(prefix, "enable", plan.enabling, nb, ns, "enabling pairs"),
        *pair_tables(prefix, "conflict", plan.conflicting, nb, ns, "conflicting pairs"),
    ]


def weight_tables(plan: LinkPlan, rule: Rule, params: ir.Params, prefix: str,
                  real: str = reals.DOUBLE) -> list[Table]:
    """The rule's weights for a rule whose link weights differ per entry (``per_sensor``):
    per precondition, per goal entry, and per pair the first step of its weight's sum
    (``0.0 + w``, in the same IEEE arithmetic as the interpreter), with the per-sensor
    weights only where some pair shares several sensors.  A rule whose weights are its
    parameters (``once``) prints them as macros instead, and gets no table.  The weights
    are computed in precision ``real``, as the interpreter computes them."""
    if rule.pair_weight == "once":
        return []
    w = rule.weights_in(plan, params, real)

    def table(prefix: str, name: str, values, comment: str) -> Table:
        return reals_table(prefix, name, values, comment, real)
    enable_first, conflict_first = linkplan.first_entries(plan.enabling), linkplan.first_entries(plan.conflicting)
    per_sensor = []
    if has_several(plan.enabling):
        per_sensor += [table(prefix, "enable_backward_weight", w.backward, "backward weight per shared sensor"),
                       table(prefix, "enable_forward_weight", w.forward, "forward weight per shared sensor")]
    if has_several(plan.conflicting):
        per_sensor.append(table(prefix, "conflict_weight", w.conflict, "conflictor weight per shared sensor"))
    n_conflict = len(plan.conflicting)
    return [
        table(prefix, "pre_weight", w.pre, "weight of a true precondition"),
        *([table(prefix, "add_goal_weight", w.add_goal, "weight per added goal")] if w.add_goal else []),
        *([table(prefix, "del_goal_weight", w.del_goal, "weight per deleted goal")] if w.del_goal else []),
        table(prefix, "enable_backward_first", [0.0 + w.backward[i] for i in enable_first],
                "per enabling pair: 0.0 + its first shared sensor's backward weight"),
        table(prefix, "enable_forward_first", [0.0 + w.forward[i] for i in enable_first],
                "per enabling pair: 0.0 + its first shared sensor's forward weight"),
        table(prefix, "conflict_take_first", [0.0 + w.conflict[i] for i in conflict_first],
                "per conflicting pair: 0.0 + its first shared sensor's weight"),
        *per_sensor,
        Table(index_ctype(n_conflict), f"{prefix}_conflict_reverse",
              tuple(str(n_conflict if r < 0 else r) for r in plan.conflict_reverse),
              "the reverse conflicting pair, N_CONFLICT for none"),
    ]


def effect_tables(plan: LinkPlan, prefix: str) -> list[Table]:
    """Add and delete lists over sensors, for the symbolic forward model of the planner."""
    ns = plan.n_sensors
    return [
        *csr(prefix, "add_sensor", plan.add_sensors, ns, "sensors in add lists"),
        *csr(prefix, "del_sensor", plan.del_sensors, ns, "sensors in delete lists"),
    ]
