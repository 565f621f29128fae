"""Where each node of the link graph goes: sensors, behaviors and goals in layers.

The paper's Figure 5 puts the sensors on top, the behaviors in the middle and the goals at
the bottom.  A layer wider than `row_width` wraps into several rows (Maes's two-handed
robot has eleven sensors and ten behaviors: one line each would be seven thousand pixels
wide), so every drawing stays readable at its natural size.  Behaviors keep their
declaration order (the order the program, the trace and the plots list them in); sensors
and goals are ordered by the mean position of the behaviors they link to, which keeps
most links short and uncrossed.

The layout reads the `bnc graph --format json` dictionary, not the IR, so that the
matplotlib drawing (`bndsl.graph_picture`), the Graphviz export and the browser viewer
(which only has a trace's header) all place the nodes alike.  The unit is the labels'
font size (an em; a character is about 0.62 of it): a renderer scales it to points.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

LAYERS = ("sensor", "behavior", "goal")
ROW_WIDTH = 96.0
"""Widest row, in ems, before a layer wraps."""
GAP = 2.0
ROW_HEIGHT = 3.2
LAYER_GAP = 5.0


@dataclass(frozen=True)
class Place:
    """One node: ``id`` is ``s:NAME``, ``b:NAME`` or ``g:NAME``; (x, y) its centre, y down."""

    id: str
    kind: str
    name: str
    x: float
    y: float
    width: float
    height: float = 1.8
    row: int = 0

    def as_json(self) -> dict[str, Any]:
        return {"id": self.id, "kind": self.kind, "name": self.name, "x": round(self.x, 3),
                "y": round(self.y, 3), "w": round(self.width, 3), "h": self.height, "row": self.row}


@dataclass(frozen=True)
class Layout:
    places: tuple[Place, ...]
    width: float
    height: float

    def by_id(self) -> dict[str, Place]:
        return {p.id: p for p in self.places}

    def as_json(self) -> dict[str, Any]:
        return {"width": round(self.width, 3), "height": round(self.height, 3),
                "nodes": [p.as_json() for p in self.places]}


def node_id(kind: str, name: str) -> str:
    return kind[0] + ":" + name


def link_ends(link: Mapping[str, str]) -> tuple[str, str]:
    """(source id, target id) of a link of `bnc graph --format json`, drawn from the
    sensor or goal to the behavior, or from behavior to behavior."""
    kind = link["type"]
    if kind == "sensor":
        return node_id("sensor", link["from"]), node_id("behavior", link["to"])
    if kind in ("goal", "protected_goal"):
        return node_id("goal", link["from"]), node_id("behavior", link["to"])
    return node_id("behavior", link["from"]), node_id("behavior", link["to"])


def label_width(name: str) -> float:
    return max(6.0, 0.62 * len(name) + 2.2)


def layered_layout(graph: Mapping[str, Any], row_width: float = ROW_WIDTH) -> Layout:
    """The layered placement of ``graph`` (a `bnc graph --format json` dictionary)."""
    behaviors = [b["name"] for b in graph.get("behaviors", [])]
    order = {name: i for i, name in enumerate(behaviors)}
    touches: dict[str, list[int]] = {}
    for link in graph.get("links", []):
        if link["type"] in ("sensor", "goal", "protected_goal"):
            kind = "sensor" if link["type"] == "sensor" else "goal"
            touches.setdefault(node_id(kind, link["from"]), []).append(order.get(link["to"], 0))
    for b in graph.get("behaviors", []):     # a sensor only added or deleted still sits near its users
        for name in list(b.get("add", [])) + list(b.get("del", [])):
            touches.setdefault(node_id("sensor", name), []).append(order[b["name"]])

    def mean_position(kind: str, names: list[str]) -> list[str]:
        def key(item: tuple[int, str]) -> tuple[float, int]:
            index, name = item
            seen = touches.get(node_id(kind, name))
            return (sum(seen) / len(seen) if seen else float(len(behaviors)), index)
        return [name for _, name in sorted(enumerate(names), key=key)]

    layers = {
        "sensor": mean_position("sensor", [s["name"] for s in graph.get("sensors", [])]),
        "behavior": behaviors,
        "goal": mean_position("goal", [g["name"] for g in graph.get("goals", [])]),
    }
    rows: list[tuple[str, list[str]]] = []
    for kind in LAYERS:
        for row in _wrap(layers[kind], row_width):
            rows.append((kind, row))
    width = max([sum(label_width(n) for n in row) + GAP * (len(row) - 1) for _, row in rows] + [label_width("")])
    places: list[Place] = []
    y = ROW_HEIGHT / 2
    previous = None
    for index, (kind, row) in enumerate(rows):
        if previous is not None and previous != kind:
            y += LAYER_GAP
        used = sum(label_width(n) for n in row) + GAP * (len(row) - 1)
        x = (width - used) / 2
        for name in row:
            w = label_width(name)
            places.append(Place(node_id(kind, name), kind, name, x + w / 2, y, w, row=index))
            x += w + GAP
        y += ROW_HEIGHT
        previous = kind
    return Layout(tuple(places), width, y - ROW_HEIGHT / 2)


def _wrap(names: list[str], row_width: float) -> list[list[str]]:
    """The fewest rows of equal counts (the last may be shorter) none of which is wider
    than ``row_width`` (unless a single name is)."""
    if not names:
        return []
    for count in range(1, len(names) + 1):
        size = -(-len(names) // count)
        rows = [names[i:i + size] for i in range(0, len(names), size)]
        if all(sum(label_width(n) for n in row) + GAP * (len(row) - 1) <= row_width for row in rows):
            return rows
    return [[name] for name in names]
