"""The behavior search tree in C: its context, sizes and tables.

The generated planner grows the tree depth-first, best child first, exactly in the order
of `runtime.planner` (spec/planner.md), and keeps one network state per *level*, not per
node: a node's children are derived one after the other from its level's state, and the
leaves are scored as they are reached, so RAM is (depth + 1) states however many of the up
to breadth^depth leaves the tree has.  Every array is sized at compile time from the
program's `breadth` and `depth`.

Transpositions (states reached twice) are not detected in C: they change only the node
count, never the chosen path (the planner's own argument, `runtime.planner.SearchTree`),
so the C tree counts every node of the plain tree.
"""

from __future__ import annotations

from dataclasses import dataclass

from bndsl import ir
from bndsl.codegen.layout import Field, Table, index_ctype, signed_ctype
from bndsl.codegen.tables import effect_tables
from bndsl.linkplan import LinkPlan
from bndsl.settings import plan_nodes

SCORE_LEXICOGRAPHIC, SCORE_PAPER, SCORE_EXPRESSION = 0, 1, 2


@dataclass
class PlanContext:
    breadth: int
    depth: int
    score_code: str | None        # C expression of the program's `score`, over `in` and `sensor`
    paper: bool
    tables: list[Table]
    behavior_ctype: str
    prefix: str
    strips: bool = False          # `state = strips`: a delete sets a count to 0, an add to 1

    @property
    def max_leaves(self) -> int:
        return self.breadth ** self.depth

    @property
    def max_nodes(self) -> int:
        return plan_nodes(self.breadth, self.depth)

    def fields(self) -> list[Field]:
        """The `NAME_planner` struct (its ``level`` and ``inputs`` members are arrays of the
        generated state and inputs structs)."""
        d, b = self.depth, self.breadth
        bt = self.behavior_ctype
        return [
            Field(f"{self.prefix}_state", "level", d + 1, "the network state of the node grown at each depth"),
            Field(f"{self.prefix}_inputs", "inputs", d + 1, "the inputs each depth's node reads"),
            Field("double", "leaf_activation", d + 1, "activation of the behavior that led to each depth"),
            Field("double", "best_activation", None, "the best leaf's activation"),
            Field("double", "best_score", None, "the best leaf's score (paper / expression scores)"),
            Field("long", "nodes", None, "nodes of the last tree"),
            Field("long", "expanded", None, "nodes expanded (spread)"),
            Field("long", "leaves", None, "leaves scored"),
            Field("int", "best_length", None, "length of the chosen path, -1 before any leaf"),
            Field("int", "best_achieved", None, "goals achieved at the best leaf"),
            Field("int", "score_mode", None, "0 lexicographic, 1 paper, 2 the program's score"),
            Field(bt, "ranked", (d + 1) * b, "children of the node at each depth, best first"),
            Field(bt, "path", d, "the path to the node being grown"),
            Field(bt, "best_path", d, "the chosen path"),
        ]


def build_plan(network: ir.Network, links: LinkPlan, prefix: str, emitter) -> PlanContext | None:
    """The planner's context, or None when the program has no `plan` block."""
    plan = network.plan
    if plan is None:
        return None
    score_code = None
    if plan.score is not None and not isinstance(plan.score, str):
        score_code = emitter.emit_real(plan.score)
    return PlanContext(
        breadth=int(plan.breadth), depth=int(plan.depth), score_code=score_code, paper=plan.score == "paper",
        tables=effect_tables(links, prefix),
        behavior_ctype=signed_ctype(-1, max(len(network.behaviors) - 1, 0)), prefix=prefix,
        strips=network.params.state == "strips",
    )


__all__ = ["PlanContext", "build_plan", "index_ctype"]
