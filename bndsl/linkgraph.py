"""The static link graph of a network (Maes 1989; `spec/design.md` section 3).

These are the *potential* links, fixed by the lists alone; which of them carry
activation at a tick depends on the propositions' truth and is the runtime's business.
Each link is labelled with the proposition that makes it (``via``), so two behaviors
linked through two propositions have two links here (the runtime counts the pair once).

- predecessor c → b via X: X is a precondition of c and in add(b) (b can make c runnable);
- successor   c → b via X: X is in add(c) and a precondition of b;
- conflictor  c → b via X: X is a precondition of c and in del(b);
- sensor      s → b: s is a precondition of b;
- goal        g → b: g is in add(b);
- protected_goal g → b: g is in del(b).

Under rule ebn the links are Dorer's (spec/semantics.md section 14), each labelled with the
literal it is about (``near`` or ``not near``):

- successor  c → b via L: L is a precondition of c and b makes it true (adds p for ``p``,
  deletes p for ``not p``); c passes its per-goal activation to b, γ · (1 − λ) · σ · ex;
- conflictor c → b via L: L is a precondition of c and b makes it false; −δ · λ · σ · ex;
- sensor     s → b via L: L is a precondition of b; its truth λ is a factor of b's
  executability (Dorer's situation link);
- goal       g → b via L: b makes g's condition L true, (γ · ι · r) · ex;
- protected_goal g → b via L: b makes it false, (−δ · ι · r) · ex;
- resource   r → b via r: b uses ``units`` of r to run.

There are no predecessor links (Dorer's code has none).

The pairs are the link plan's (`bndsl.linkplan`), which every engine spreads over.
"""

from __future__ import annotations

from dataclasses import dataclass

from bndsl import ir, linkplan, rules

LINK_TYPES = ("predecessor", "successor", "conflictor", "sensor", "goal", "protected_goal")
EBN_LINK_MEANINGS = {
    "successor": "successor: the target makes its precondition true",
    "conflictor": "conflictor: the target makes its precondition false",
    "sensor": "sensor: a precondition's truth (executability)",
    "goal": "goal: the behavior makes its condition true",
    "protected_goal": "protected goal: the behavior makes it false",
    "resource": "resource: units the behavior uses",
}
"""Rule ebn's link kinds, in the order of `ebn_links`, with what each means (the legends)."""
EBN_LINK_TYPES = tuple(EBN_LINK_MEANINGS)


@dataclass(frozen=True, order=True)
class Link:
    type: str
    source: str     # `from` in JSON
    target: str     # `to` in JSON
    via: str
    units: int | None = None
    """Of a resource link: the units the behavior uses."""

    def to_json(self) -> dict:
        link = {"type": self.type, "from": self.source, "to": self.target, "via": self.via}
        if self.units is not None:
            link["units"] = self.units
        return link


def build_links(network: ir.Network) -> list[Link]:
    """Every potential link, from the link plan (`bndsl.linkplan`): per behavior its
    predecessor, successor and conflictor links (in pair order, each shared proposition
    once), then the sensor, goal and protected-goal links of every behavior (under rule
    ebn `ebn_links`)."""
    if rules.is_ebn(network.params.rule):
        return ebn_links(network)
    plan = linkplan.derive(network)
    behaviors = [b.name for b in network.behaviors]
    sensors = [s.name for s in network.sensors]
    goals = [g.name for g in network.goals]
    internal: list[list[Link]] = [[] for _ in behaviors]
    for kind, pairs, source_is_holder in (("predecessor", plan.enabling, True),
                                          ("successor", plan.enabling, False),
                                          ("conflictor", plan.conflicting, True)):
        for pair in pairs:
            source, target = (pair.holder, pair.other) if source_is_holder else (pair.other, pair.holder)
            internal[source] += [Link(kind, behaviors[source], behaviors[target], sensors[x]) for x in pair.shared]
    links = [link for rows in internal for link in rows]
    for k, name in enumerate(behaviors):
        links += [Link("sensor", sensors[s], name, sensors[s]) for s in plan.pre[k]]
        links += [Link("goal", goals[g], name, goals[g]) for g in plan.add_goals[k]]
        links += [Link("protected_goal", goals[g], name, goals[g]) for g in plan.del_goals[k]]
    return links


def literal(network: ir.Network, sensor: int, negated: bool) -> str:
    """A proposition as a precondition or goal condition reads it: ``p`` or ``not p``."""
    return ("not " if negated else "") + network.sensors[sensor].name


def goal_condition(network: ir.Network, goal: int) -> str:
    """What a goal's links are about: its sensor's literal, or the goal's own name."""
    g = network.goals[goal]
    return g.name if g.sensor is None else literal(network, g.sensor, g.negated)


def ebn_links(network: ir.Network) -> list[Link]:
    """Dorer's links (see the module): per behavior the successor and conflictor links
    of which it holds the precondition (in pair order), then every behavior's sensor,
    goal, protected-goal and resource links."""
    plan = linkplan.derive(network)
    behaviors = [b.name for b in network.behaviors]
    negated = [set(row) for row in plan.pre_negated]
    internal: list[list[Link]] = [[] for _ in behaviors]
    for kind, pairs in (("successor", plan.enabling), ("conflictor", plan.conflicting)):
        for pair in pairs:
            internal[pair.holder] += [Link(kind, behaviors[pair.holder], behaviors[pair.other],
                                           literal(network, x, x in negated[pair.holder])) for x in pair.shared]
    links = [link for rows in internal for link in rows]
    goals = [g.name for g in network.goals]
    for k, (name, behavior) in enumerate(zip(behaviors, network.behaviors)):
        links += [Link("sensor", network.sensors[s].name, name, literal(network, s, s in negated[k]))
                  for s in plan.pre[k]]
        links += [Link("goal", goals[g], name, goal_condition(network, g)) for g in plan.add_goals[k]]
        links += [Link("protected_goal", goals[g], name, goal_condition(network, g)) for g in plan.del_goals[k]]
        links += [Link("resource", network.resources[r].name, name, network.resources[r].name, units)
                  for r, units in behavior.uses]
    return links


def graph_json(network: ir.Network) -> dict:
    """The JSON of `bnc graph --format json` (`spec/design.md` section 4)."""
    from dataclasses import asdict

    params = asdict(network.params)
    ebn = rules.is_ebn(network.params.rule)
    if network.plan is not None:
        plan = network.plan
        params["plan"] = {
            "breadth": plan.breadth,
            "depth": plan.depth,
            "score": plan.score if isinstance(plan.score, str) or plan.score is None else "expression",
            "execute": plan.execute,
            "transpositions": plan.transpositions,
        }
    return {
        "network": network.name,
        "params": params,
        "sensors": [
            {"name": s.name, "kind": "state" if s.is_state else "computed", "init": network.init[i]}
            for i, s in enumerate(network.sensors)
        ],
        "goals": [
            {"name": g.name, "sensor": network.sensors[g.sensor].name if g.sensor is not None else None,
             **({"permanent": True} if g.permanent else {}), **({"negated": True} if g.negated else {})}
            for g in network.goals
        ],
        "behaviors": [
            {
                "name": b.name,
                "pre": [literal(network, s, s in b.pre_negated) for s in b.pre],
                "add": _list_names(network, b.add_sensors, b.add_goals),
                "del": _list_names(network, b.del_sensors, b.del_goals),
                **({"uses": [{"resource": network.resources[r].name, "units": units} for r, units in b.uses]}
                   if ebn else {}),
            }
            for b in network.behaviors
        ],
        **({"resources": [{"name": r.name, "units": r.units} for r in network.resources]} if ebn else {}),
        "links": [link.to_json() for link in build_links(network)],
    }


def _list_names(network: ir.Network, sensors: tuple[int, ...], goals: tuple[int, ...]) -> list[str]:
    """An add/delete list's names: its sensors, then the goals that are not also sensors
    (a `goal NAME` on a sensor is named once; a `goal not NAME` is reached through its
    sensor, in the other list, and never named).  The IR keeps the two apart, so the
    written interleaving of sensors and goals is not preserved."""
    names = [network.sensors[s].name for s in sensors]
    names += [network.goals[g].name for g in goals
              if network.goals[g].name not in names and not network.goals[g].negated]
    return names
