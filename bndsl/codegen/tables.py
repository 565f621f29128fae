"""The constant tables a generated network spreads activation over.

Lists are stored CSR-style: ``X_start[k] .. X_start[k+1]`` indexes into ``X`` for row *k*.
Behavior pairs are the static links of DESIGN.md section 3, each ordered pair once, with
the propositions that make it; which pairs are *active* depends on those propositions'
truth in a tick, which the generated code tests:

- *enabling* pairs ``(holder, adder)``: some sensor is a precondition of ``holder`` and in
  the add list of ``adder``.  While one of them is false the pair is both the holder's
  active predecessor link (P(holder, adder)) and, when ``adder`` is executable, the
  adder's active successor link (U(adder, holder)).
- *conflicting* pairs ``(holder, deleter)``: some sensor is a precondition of ``holder``
  and in the delete list of ``deleter``; active (C(holder, deleter)) while one is true.

Pairs are sorted by (holder, other) so every receiver accumulates its inputs in ascending
order of the sending behavior, the order a matrix product over behaviors sums in.
"""

from __future__ import annotations

from collections import Counter

from bndsl import ir
from bndsl.expressions import ieee_divide
from bndsl.codegen.layout import Table, index_ctype
from bndsl.codegen.numbers import c_double


def csr(prefix: str, name: str, rows: list[list[int]], value_limit: int, comment: str) -> list[Table]:
    """Two tables, ``name_start`` (len(rows)+1 offsets) and ``name`` (the values)."""
    starts, values = [0], []
    for row in rows:
        values.extend(row)
        starts.append(len(values))
    return [
        Table(index_ctype(starts[-1]), f"{prefix}_{name}_start", tuple(map(str, starts)), f"{comment}: row offsets"),
        Table(index_ctype(max(value_limit - 1, 0)), f"{prefix}_{name}", tuple(map(str, values)), comment),
    ]


def pairs(network: ir.Network, other_list: str) -> list[tuple[int, int, list[int]]]:
    """``(holder, other, shared sensors)`` for each ordered pair of distinct behaviors where
    a precondition of ``holder`` is in ``other``'s ``other_list`` (add_sensors/del_sensors)."""
    holders: dict[int, list[int]] = {}
    for h, holder in enumerate(network.behaviors):
        for s in set(holder.pre):
            holders.setdefault(s, []).append(h)
    shared: dict[tuple[int, int], set[int]] = {}
    for o, other in enumerate(network.behaviors):
        for s in set(getattr(other, other_list)):
            for h in holders.get(s, ()):
                if h != o:
                    shared.setdefault((h, o), set()).add(s)
    return [(h, o, sorted(props)) for (h, o), props in sorted(shared.items())]


def pair_tables(prefix: str, name: str, found: list[tuple[int, int, list[int]]], nb: int, ns: int,
                comment: str) -> list[Table]:
    """Holder, other and shared sensors per pair; besides the CSR of all shared sensors, each
    pair's first one directly and the (few) pairs sharing more, so that the per-tick pass
    over the pairs reads one sensor index per pair and tests the rest only where they are."""
    bt = index_ctype(max(nb - 1, 0))
    multi = has_several(found)
    return [
        Table(bt, f"{prefix}_{name}_holder", tuple(str(h) for h, _, _ in found), f"{comment}: precondition holder"),
        Table(bt, f"{prefix}_{name}_other", tuple(str(o) for _, o, _ in found), f"{comment}: the other behavior"),
        Table(index_ctype(max(ns - 1, 0)), f"{prefix}_{name}_first", tuple(str(s[0]) for _, _, s in found),
              f"{comment}: the first shared sensor"),
        *(several_sensors(prefix, name, found, ns, comment) if multi else []),
    ]


def several_sensors(prefix: str, name: str, found: list[tuple[int, int, list[int]]], ns: int,
                    comment: str) -> list[Table]:
    """For networks where some pair shares several sensors: those pairs (ascending, then the
    pair count as a sentinel) and every pair's shared sensors, CSR."""
    multi = [k for k, (_, _, shared) in enumerate(found) if len(shared) > 1]
    return [
        Table(index_ctype(len(found)), f"{prefix}_{name}_multi", tuple(map(str, multi + [len(found)])),
              f"{comment}: those sharing several sensors, ascending, then N (a sentinel)"),
        *csr(prefix, f"{name}_sensor", [s for _, _, s in found], ns, f"{comment}: shared sensors"),
    ]


def has_several(found: list[tuple[int, int, list[int]]]) -> bool:
    return any(len(shared) > 1 for _, _, shared in found)


def goal_behaviors(network: ir.Network) -> list[int]:
    """The behaviors whose delta2 is not just 0.0: those listing a goal."""
    return [k for k, b in enumerate(network.behaviors) if b.add_goals or b.del_goals]


def unique(entries: tuple[int, ...]) -> list[int]:
    """A list's entries as the semantics count them: each once, in index order."""
    return sorted(set(entries))


def doubles(prefix: str, name: str, values: list[float], comment: str) -> Table:
    return Table("double", f"{prefix}_{name}", tuple(c_double(v) for v in values), comment)


def spreading_tables(network: ir.Network, prefix: str, rule: str, enabling, conflicting) -> list[Table]:
    """Every constant table of the spreading code for ``rule`` (spec/semantics.md 3-5),
    given the network's enabling and conflicting `pairs`."""
    nb, ns, ng = len(network.behaviors), len(network.sensors), len(network.goals)
    bs = network.behaviors
    tables = [
        *csr(prefix, "pre", [unique(b.pre) for b in bs], ns, "preconditions"),
        # goal lists only where some behavior has one: the code reading them is left out too
        *(csr(prefix, "add_goal", [unique(b.add_goals) for b in bs], ng, "goals in add lists")
          if any(b.add_goals for b in bs) else []),
        *(csr(prefix, "del_goal", [unique(b.del_goals) for b in bs], ng, "goals in delete lists")
          if any(b.del_goals for b in bs) else []),
        *([Table(index_ctype(max(nb - 1, 0)), f"{prefix}_goal_behavior", tuple(map(str, goal_behaviors(network))),
                 "the behaviors with a goal in their add or delete list, ascending")]
          if goal_behaviors(network) else []),
        *pair_tables(prefix, "enable", enabling, nb, ns, "enabling pairs"),
        *pair_tables(prefix, "conflict", conflicting, nb, ns, "conflicting pairs"),
    ]
    if rule == "maes89":
        tables += maes_tables(network, prefix, enabling, conflicting)
    return tables


def maes_tables(network: ir.Network, prefix: str, enabling, conflicting) -> list[Table]:
    """Maes's divisors folded into one weight per table entry, computed in the same order
    of IEEE operations as the interpreter (``phi / #M(s) / #c(b)`` and so on), so both
    backends use bit-identical weights."""
    p = network.params
    phi, gamma, delta = float(p.phi), float(p.gamma), float(p.delta)
    bs = network.behaviors
    needers = Counter(s for b in bs for s in unique(b.pre))
    adders = Counter(s for b in bs for s in unique(b.add_sensors))
    deleters = Counter(s for b in bs for s in unique(b.del_sensors))
    goal_adders = Counter(g for b in bs for g in unique(b.add_goals))
    goal_deleters = Counter(g for b in bs for g in unique(b.del_goals))

    def list_size(b: ir.Behavior, sensors: tuple[int, ...], goals: tuple[int, ...]) -> float:
        listed = set(sensors)
        extra = sum(0.0 if network.goals[g].sensor is not None and network.goals[g].sensor in listed else 1.0
                    for g in unique(goals))
        return float(len(listed)) + extra

    n_pre = [float(len(set(b.pre))) for b in bs]
    n_add = [list_size(b, b.add_sensors, b.add_goals) for b in bs]
    n_del = [list_size(b, b.del_sensors, b.del_goals) for b in bs]
    div = ieee_divide
    pre_w = [div(div(phi, needers[s]), n_pre[k]) for k, b in enumerate(bs) for s in unique(b.pre)]
    addg_w = [div(div(gamma, goal_adders[g]), n_add[k]) for k, b in enumerate(bs) for g in unique(b.add_goals)]
    delg_w = [div(div(delta, goal_deleters[g]), n_del[k]) for k, b in enumerate(bs) for g in unique(b.del_goals)]
    ratio = div(phi, gamma)
    backward = [div(div(1.0, adders[x]), n_add[q]) for _, q, shared in enabling for x in shared]
    forward = [div(div(ratio, needers[x]), n_pre[h]) for h, _, shared in enabling for x in shared]
    take = [div(div(div(delta, gamma), deleters[x]), n_del[d]) for _, d, shared in conflicting for x in shared]
    index = {(h, d): k for k, (h, d, _) in enumerate(conflicting)}
    reverse = [index.get((d, h), len(conflicting)) for h, d, _ in conflicting]
    firsts = first_entries(enabling)
    per_sensor = []
    if has_several(enabling):
        per_sensor += [doubles(prefix, "enable_backward_weight", backward, "1 / #A(x) / #a(adder) per shared sensor"),
                       doubles(prefix, "enable_forward_weight", forward,
                               "(phi / gamma) / #M(x) / #c(holder) per shared sensor")]
    if has_several(conflicting):
        per_sensor.append(doubles(prefix, "conflict_weight", take,
                                  "(delta / gamma) / #U(x) / #d(deleter) per shared sensor"))
    return [
        doubles(prefix, "pre_weight", pre_w, "phi / #M(s) / #c(b) per precondition"),
        *([doubles(prefix, "add_goal_weight", addg_w, "gamma / #A(g) / #a(b) per added goal")] if addg_w else []),
        *([doubles(prefix, "del_goal_weight", delg_w, "delta / #U(g) / #d(b) per deleted goal")] if delg_w else []),
        # 0.0 + w: the first step of a pair's sum, done here in the same IEEE arithmetic
        doubles(prefix, "enable_backward_first", [0.0 + backward[i] for i in firsts],
                "per enabling pair: 0.0 + its first shared sensor's backward weight"),
        doubles(prefix, "enable_forward_first", [0.0 + forward[i] for i in firsts],
                "per enabling pair: 0.0 + its first shared sensor's forward weight"),
        doubles(prefix, "conflict_take_first", [0.0 + take[i] for i in first_entries(conflicting)],
                "per conflicting pair: 0.0 + its first shared sensor's weight"),
        *per_sensor,
        Table(index_ctype(len(conflicting)), f"{prefix}_conflict_reverse",
              tuple(map(str, reverse)), "the reverse conflicting pair, N_CONFLICT for none"),
    ]


def first_entries(found: list[tuple[int, int, list[int]]]) -> list[int]:
    """Per pair, the position of its first shared sensor in the CSR of all of them."""
    positions, at = [], 0
    for _, _, shared in found:
        positions.append(at)
        at += len(shared)
    return positions


def effect_tables(network: ir.Network, prefix: str) -> list[Table]:
    """Add and delete lists over sensors, for the symbolic forward model of the planner."""
    ns = len(network.sensors)
    bs = network.behaviors
    return [
        *csr(prefix, "add_sensor", [unique(b.add_sensors) for b in bs], ns, "sensors in add lists"),
        *csr(prefix, "del_sensor", [unique(b.del_sensors) for b in bs], ns, "sensors in delete lists"),
    ]


def pair_count(tables: list[Table], name: str) -> int:
    """How many pairs of kind ``name`` (enable, conflict) the tables hold."""
    return len(next(t for t in tables if t.name.endswith(f"_{name}_holder")).values)
