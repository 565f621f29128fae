"""The search tree of one planning decision as JSON (the paper's Figure 2).

One serialisation for both places a tree is shown: `bnc plan --format json` (`plan_json`)
and the tree records of a trace (`tree_record`), written once per decision before the tick
record of the tick it planned; the tick records that follow the plan name it by
``decision``, so a plan executed over many ticks is stored once.

Each node holds its behavior and the activation that ranked it, its depth, the goals
achieved there, whether it lies on the chosen path (the root always does), why it is a leaf
(``depth``, ``goals``, ``dead_end``, or ``transposition``: a duplicate of an earlier node,
not expanded) with the leaf's ``score``, and in a trace, for an expanded node, ``pruned``:
the executable behaviors it did not expand because only the ``breadth`` most active are.
Under rule ebn a node's step may run several behaviors (the parent tick's running set,
spec/planner.md section 1), so both places give every node below the root ``running``,
and the document the chosen path's running sets beside ``sequence``; the other rules'
output has no such key and keeps its bytes.  A trace stores no wall-clock time, so the
same run writes the same bytes; `bnc plan` adds the build's milliseconds (``ms``).
"""

from __future__ import annotations

from typing import Any, Callable

import numpy as np

from bndsl import ir
from bndsl.runtime.planner import SearchNode, SearchTree
from bndsl.runtime.trace import json_number


def tree_root_json(tree: SearchTree, behavior_names: tuple[str, ...] | list[str], *,
                   trace: bool, step: Callable[[SearchNode], tuple[int, ...]] | None = None) -> dict[str, Any]:
    """The nodes from the root down.  For a ``trace`` each expanded node lists the
    executable behaviors beyond the breadth, and a non-finite score is a string
    (`trace.json_number`: trace lines are strict JSON).  With ``step`` (rule ebn:
    `Planner.step`) every node below the root lists ``running``, the behaviors its step
    runs in grant order, ``behavior`` the first of them."""
    number = json_number if trace else (lambda value: value)
    chosen = {id(node) for node in tree.best.path()} | {id(tree.root)}

    def node_json(node: SearchNode) -> dict[str, Any]:
        item: dict[str, Any] = {
            "behavior": None if node.behavior is None else behavior_names[node.behavior],
            "depth": node.depth,
            "activation": node.activation,
            "goals_achieved": node.achieved,
            "chosen": id(node) in chosen,
        }
        if step is not None and node.behavior is not None:
            item["running"] = [behavior_names[b] for b in step(node)]
        if node.stop is not None:
            item["stop"] = node.stop
            if node.score is not None:
                score = node.score
                item["score"] = [number(v) for v in score] if isinstance(score, tuple) else number(score)
        if trace and node.tick is not None:
            kept = {child.behavior for child in node.children}
            item["pruned"] = [
                {"behavior": behavior_names[b], "activation": float(node.tick.activation[b])}
                for b in np.flatnonzero(node.tick.executable).tolist() if b not in kept]
        if node.children:
            item["children"] = [node_json(child) for child in node.children]
        return item

    return node_json(tree.root)


def tree_counts(tree: SearchTree, plan: ir.Plan) -> dict[str, Any]:
    """The settings the tree was built with and its size.  A best-first search also names
    its budget of expansions; its ``depth`` and ``score`` are the plan block's, which bound
    and score only the fixed-depth tree."""
    return {
        "breadth": plan.breadth,
        **({"budget": plan.budget} if plan.budget > 0 else {}),
        "depth": plan.depth,
        "score": tree.score_mode,
        "nodes": tree.nodes,
        "expanded": tree.expanded,
        "leaves": tree.leaves,
        "transposition_hits": tree.transposition_hits,
    }


def plan_steps(tree: SearchTree, behavior_names: tuple[str, ...] | list[str],
               step: Callable[[SearchNode], tuple[int, ...]] | None) -> dict[str, Any]:
    """``sequence``, the chosen path's behaviors, and with ``step`` (rule ebn) ``running``,
    each of its steps' running sets."""
    steps: dict[str, Any] = {"sequence": [behavior_names[b] for b in tree.sequence]}
    if step is not None:
        steps["running"] = [[behavior_names[b] for b in step(node)] for node in tree.best.path()]
    return steps


def plan_json(network_name: str, tree: SearchTree, behavior_names: tuple[str, ...] | list[str],
              plan: ir.Plan, step: Callable[[SearchNode], tuple[int, ...]] | None = None) -> dict[str, Any]:
    """What `bnc plan --format json` prints (``step``: see `tree_root_json`)."""
    return {
        "network": network_name,
        **tree_counts(tree, plan),
        "ms": round(tree.seconds * 1000, 3),
        **plan_steps(tree, behavior_names, step),
        "tree": tree_root_json(tree, behavior_names, trace=False, step=step),
    }


def tree_record(tree: SearchTree, behavior_names: tuple[str, ...] | list[str], decision: int, tick: int,
                plan: ir.Plan, step: Callable[[SearchNode], tuple[int, ...]] | None = None) -> dict[str, Any]:
    """The trace record of decision number ``decision``, planned at ``tick`` (``step``:
    see `tree_root_json`)."""
    return {
        "record": "tree",
        "decision": decision,
        "tick": tick,
        **tree_counts(tree, plan),
        **plan_steps(tree, behavior_names, step),
        "root": tree_root_json(tree, behavior_names, trace=True, step=step),
    }
