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

The pairs are the link plan's (`bndsl.linkplan`), which every engine spreads over.
"""

from __future__ import annotations

from dataclasses import dataclass

from bndsl import ir, linkplan

LINK_TYPES = ("predecessor", "successor", "conflictor", "sensor", "goal", "protected_goal")


@dataclass(frozen=True, order=True)
class Link:
    type: str
    source: str     # `from` in JSON
    target: str     # `to` in JSON
    via: str

    def to_json(self) -> dict:
        return {"type": self.type, "from": self.source, "to": self.target, "via": self.via}


def build_links(network: ir.Network) -> list[Link]:
    """Every potential link, from the link plan (`bndsl.linkplan`): per behavior its
    predecessor, successor and conflictor links (in pair order, each shared proposition
    once), then the sensor, goal and protected-goal links of every behavior."""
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


def graph_json(network: ir.Network) -> dict:
    """The JSON of `bnc graph --format json` (`spec/design.md` section 4)."""
    from dataclasses import asdict

    params = asdict(network.params)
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
             **({"permanent": True} if g.permanent else {})}
            for g in network.goals
        ],
        "behaviors": [
            {
                "name": b.name,
                "pre": [network.sensors[s].name for s in b.pre],
                "add": _list_names(network, b.add_sensors, b.add_goals),
                "del": _list_names(network, b.del_sensors, b.del_goals),
            }
            for b in network.behaviors
        ],
        "links": [link.to_json() for link in build_links(network)],
    }


def _list_names(network: ir.Network, sensors: tuple[int, ...], goals: tuple[int, ...]) -> list[str]:
    """An add/delete list's names: its sensors, then the goals that are not also sensors
    (a `goal NAME` on a sensor is named once).  The IR keeps the two apart, so the
    written interleaving of sensors and goals is not preserved."""
    names = [network.sensors[s].name for s in sensors]
    names += [network.goals[g].name for g in goals if network.goals[g].name not in names]
    return names
