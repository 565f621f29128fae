"""The static link graph of a network (Maes 1989; DESIGN.md section 3).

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

Built with per-proposition indexes, so the cost is linear in the number of links.
"""

from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass

from bndsl import ir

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
    behaviors = network.behaviors
    sensors = network.sensors
    goals = network.goals
    needing: dict[int, list[int]] = defaultdict(list)     # sensor -> behaviors with it in pre
    adding: dict[int, list[int]] = defaultdict(list)
    deleting: dict[int, list[int]] = defaultdict(list)
    for k, b in enumerate(behaviors):
        for s in b.pre:
            needing[s].append(k)
        for s in b.add_sensors:
            adding[s].append(k)
        for s in b.del_sensors:
            deleting[s].append(k)

    links: list[Link] = []
    for c, bc in enumerate(behaviors):
        for x in bc.pre:
            for b in adding[x]:
                if b != c:
                    links.append(Link("predecessor", bc.name, behaviors[b].name, sensors[x].name))
        for x in bc.add_sensors:
            for b in needing[x]:
                if b != c:
                    links.append(Link("successor", bc.name, behaviors[b].name, sensors[x].name))
        for x in bc.pre:
            for b in deleting[x]:
                if b != c:
                    links.append(Link("conflictor", bc.name, behaviors[b].name, sensors[x].name))
    for k, b in enumerate(behaviors):
        for s in b.pre:
            links.append(Link("sensor", sensors[s].name, b.name, sensors[s].name))
        for g in b.add_goals:
            links.append(Link("goal", goals[g].name, b.name, goals[g].name))
        for g in b.del_goals:
            links.append(Link("protected_goal", goals[g].name, b.name, goals[g].name))
    return links


def graph_json(network: ir.Network) -> dict:
    """The JSON of `bnc graph --format json` (DESIGN.md section 4)."""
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
            {"name": g.name, "sensor": network.sensors[g.sensor].name if g.sensor is not None else None}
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
