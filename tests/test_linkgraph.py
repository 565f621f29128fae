"""The link graph of the Khepera program is exactly what Table 1 implies.

Table 1 of Min, Kim & Cho is written out here by hand, and the links are computed from it
by brute force over every ordered pair of behaviors and every proposition, straight from
the definitions in `spec/design.md` section 3, without the project's own link-graph code.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from example_files import VALID_EXAMPLES

import bndsl
from bndsl.cli.main import main
from bndsl.linkgraph import build_links

ROOT = Path(__file__).resolve().parent.parent
KHEPERA = ROOT / "examples" / "khepera.bn"

SENSORS = ["in_recharge_area", "near_recharge_area", "obstacle_close", "light_low", "nothing_around"]
GOALS = ["full_battery", "not_zero_battery"]
TABLE_1 = {  # behavior: (preconditions, add list, delete list)
    "recharge_battery": (["in_recharge_area"], ["full_battery", "not_zero_battery"], []),
    "follow_light": (["light_low", "near_recharge_area"], ["in_recharge_area"], []),
    "avoid_obstacles": (["obstacle_close"], ["nothing_around"], ["obstacle_close"]),
    "go_straight": (["nothing_around"], ["obstacle_close", "in_recharge_area", "near_recharge_area"], []),
}


def brute_force_links(table, sensors, goals):
    links = set()
    for c, (pre_c, add_c, del_c) in table.items():
        for b, (pre_b, add_b, del_b) in table.items():
            if b == c:
                continue
            for x in sensors:
                if x in pre_c and x in add_b:
                    links.add(("predecessor", c, b, x))
                if x in add_c and x in pre_b:
                    links.add(("successor", c, b, x))
                if x in pre_c and x in del_b:
                    links.add(("conflictor", c, b, x))
    for b, (pre, add, dele) in table.items():
        links |= {("sensor", s, b, s) for s in pre}
        links |= {("goal", g, b, g) for g in add if g in goals}
        links |= {("protected_goal", g, b, g) for g in dele if g in goals}
    return links


def graph_of(path: Path, capsys) -> dict:
    assert main(["graph", str(path), "--format", "json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_khepera_lists_are_table_1(capsys):
    graph = graph_of(KHEPERA, capsys)
    assert [s["name"] for s in graph["sensors"]] == SENSORS
    assert [g["name"] for g in graph["goals"]] == GOALS
    assert {b["name"]: (b["pre"], b["add"], b["del"]) for b in graph["behaviors"]} == TABLE_1


def test_khepera_links_are_exactly_those_table_1_implies(capsys):
    graph = graph_of(KHEPERA, capsys)
    got = [(link["type"], link["from"], link["to"], link["via"]) for link in graph["links"]]
    assert len(got) == len(set(got)), "a link is listed twice"
    assert set(got) == brute_force_links(TABLE_1, SENSORS, GOALS)


def test_graph_json_has_the_contract_keys(capsys):
    graph = graph_of(KHEPERA, capsys)
    assert set(graph) >= {"network", "params", "sensors", "goals", "behaviors", "links"}
    assert graph["network"] == "khepera"
    for link in graph["links"]:
        assert set(link) == {"type", "from", "to", "via"}
        assert link["type"] in {"predecessor", "successor", "conflictor", "sensor", "goal", "protected_goal"}


def ebn_brute_force_links(network) -> set:
    """Dorer's links (spec/semantics.md section 14) over every ordered pair and sensor,
    from the lists as literals: an effect `add p` is the literal p, `del p` is `not p`; it
    feeds a precondition or goal condition equal to it and inhibits its inverse."""
    def effects(b):
        return {network.sensors[s].name for s in b.add_sensors} | {"not " + network.sensors[s].name for s in b.del_sensors}

    def preconditions(b):
        return {("not " if s in b.pre_negated else "") + network.sensors[s].name for s in b.pre}

    def inverse(text):
        return text[4:] if text.startswith("not ") else "not " + text

    links = set()
    for c in network.behaviors:
        for b in network.behaviors:
            if b is c:
                continue
            for x in preconditions(c):
                if x in effects(b):
                    links.add(("successor", c.name, b.name, x))
                if inverse(x) in effects(b):
                    links.add(("conflictor", c.name, b.name, x))
    for b in network.behaviors:
        links |= {("sensor", x.removeprefix("not "), b.name, x) for x in preconditions(b)}
        links |= {("resource", network.resources[r].name, b.name, network.resources[r].name) for r, _ in b.uses}
        for j, g in enumerate(network.goals):
            if g.sensor is None:
                condition = g.name
                makes = j in b.add_goals
                undoes = j in b.del_goals
            else:
                condition = ("not " if g.negated else "") + network.sensors[g.sensor].name
                makes, undoes = condition in effects(b), inverse(condition) in effects(b)
            if makes:
                links.add(("goal", g.name, b.name, condition))
            if undoes:
                links.add(("protected_goal", g.name, b.name, condition))
    return links


@pytest.mark.parametrize("path", VALID_EXAMPLES + [ROOT / "spec" / "conformance" / "ebn_negation" / "network.bn"],
                         ids=lambda p: p.name if p.parent.name == "examples" else p.parent.name)
def test_every_example_links_match_brute_force(path):
    network = bndsl.load(path)
    if network.params.rule == "ebn":
        got = [(link.type, link.source, link.target, link.via) for link in build_links(network)]
        assert len(got) == len(set(got)) and set(got) == ebn_brute_force_links(network)
        return
    sensors = [s.name for s in network.sensors]
    goals = [g.name for g in network.goals]

    def names(sensor_ids, goal_ids):
        listed = [network.sensors[i].name for i in sensor_ids]
        return listed + [network.goals[g].name for g in goal_ids if network.goals[g].name not in listed]

    table = {b.name: ([network.sensors[i].name for i in b.pre], names(b.add_sensors, b.add_goals),
                      names(b.del_sensors, b.del_goals)) for b in network.behaviors}
    got = {(link.type, link.source, link.target, link.via) for link in build_links(network)}
    assert got == brute_force_links(table, sensors, goals)


def test_dot_export_draws_the_three_ranks(capsys):
    assert main(["graph", str(KHEPERA), "--format", "dot"]) == 0
    dot = capsys.readouterr().out
    assert dot.startswith('digraph "khepera" {') and dot.rstrip().endswith("}")
    for cluster in ("cluster_sensors", "cluster_behaviors", "cluster_goals"):
        assert cluster in dot
    assert '"b:avoid_obstacles" -> "b:go_straight" [style=dashed' in dot   # successor: dashed
    assert '"b:go_straight" -> "b:avoid_obstacles" [style=solid' in dot    # predecessor: solid


def test_an_ebn_graph_shows_dorers_link_kinds(capsys):
    """Under rule ebn: no predecessor links, successors and conflictors between the holder
    of a precondition and who makes it true or false, negated literals, resources."""
    path = ROOT / "spec" / "conformance" / "ebn_negation" / "network.bn"
    graph = graph_of(path, capsys)
    kinds = {link["type"] for link in graph["links"]}
    assert kinds == {"successor", "conflictor", "sensor", "goal", "protected_goal", "resource"}
    links = {(link["type"], link["from"], link["to"], link["via"]) for link in graph["links"]}
    # grab needs `not near`: back_off (del near) makes it true, approach (add near) false
    assert ("successor", "grab", "back_off", "not near") in links
    assert ("conflictor", "grab", "approach", "not near") in links
    assert ("goal", "not_near", "back_off", "not near") in links
    assert ("protected_goal", "not_near", "approach", "not near") in links
    assert {"type": "resource", "from": "hand", "to": "deliver", "via": "hand", "units": 1} in graph["links"]
    grab = next(b for b in graph["behaviors"] if b["name"] == "grab")
    assert grab["pre"] == ["not holding", "not near"] and grab["uses"] == [{"resource": "hand", "units": 1}]
    approach = next(b for b in graph["behaviors"] if b["name"] == "approach")
    assert approach["add"] == ["near"] and approach["del"] == []      # `not_near` is reached through near
    assert graph["resources"] == [{"name": "wheels", "units": 1}, {"name": "hand", "units": 1}]
    assert main(["graph", str(path), "--format", "dot"]) == 0
    dot = capsys.readouterr().out
    assert "predecessor" not in dot and '"r:hand" -> "b:deliver"' in dot
    assert "successor: the target makes its precondition true" in dot
