"""The search tree of one planning decision as a trace record (the paper's Figure 2).

Written once per decision, before the tick record of the tick it planned; the tick
records that follow the plan name it by ``decision``, so a plan executed over many ticks
is stored once.  Each node holds its behavior and the activation that ranked it, its depth,
the goals achieved there, whether it lies on the chosen path, why it is a leaf (``depth``,
``goals``, ``dead_end``, or ``transposition``: a duplicate of an earlier node, not
expanded) and, for an expanded node, ``pruned``: the executable behaviors it did not
expand because only the ``breadth`` most active are.  No wall-clock time is stored, so
the same run writes the same bytes.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from bndsl.runtime.planner import SearchNode, SearchTree


def tree_record(tree: SearchTree, behavior_names: tuple[str, ...], decision: int, tick: int,
                breadth: int, depth: int) -> dict[str, Any]:
    chosen = {id(node) for node in tree.best.path()}

    def node_json(node: SearchNode) -> dict[str, Any]:
        item: dict[str, Any] = {
            "behavior": None if node.behavior is None else behavior_names[node.behavior],
            "activation": node.activation,
            "depth": node.depth,
            "goals_achieved": node.achieved,
            "chosen": id(node) in chosen,
        }
        if node.stop is not None:
            item["stop"] = node.stop
        if node.tick is not None:
            kept = {child.behavior for child in node.children}
            item["pruned"] = [
                {"behavior": behavior_names[b], "activation": float(node.tick.activation[b])}
                for b in np.flatnonzero(node.tick.executable).tolist() if b not in kept]
        if node.children:
            item["children"] = [node_json(child) for child in node.children]
        return item

    return {
        "record": "tree",
        "decision": decision,
        "tick": tick,
        "breadth": breadth,
        "depth": depth,
        "score": tree.score_mode,
        "nodes": tree.nodes,
        "expanded": tree.expanded,
        "transposition_hits": tree.transposition_hits,
        "sequence": [behavior_names[b] for b in tree.sequence],
        "root": node_json(tree.root),
    }
