"""The behavior search tree: time per decision and how it grows with depth and breadth.

The model is the symbolic Khepera network (`examples/khepera_symbolic.bn`: the paper's
four behaviors and five propositions, changed only by add and delete lists).  As
written, `go_straight` adds `in_recharge_area` and the goals are reached two steps from
the start, so the tree stays small; the *full* variant takes the goals out of
`recharge_battery`'s add list, so no branch ends early and every decision builds the
whole tree (the worst case the paper's breadth 2 / depth 8 allows).  Each figure is the
best of several builds (the machine is shared), with the transposition table off and
on; the tables also give nodes per second and the growth ratios of the same run.
Target (issue 4): a breadth-2, depth-8 symbolic decision in under 20 ms.
"""

from __future__ import annotations

import dataclasses
import sys
import time
from pathlib import Path

import bndsl
from bndsl import ir
from bndsl.runtime.interpreter import Interpreter
from bndsl.runtime.planner import Planner, SearchTree
from bndsl.runtime.worlds.symbolic import SymbolicModel

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
TARGET_MS = 20.0


def khepera_networks() -> dict[str, ir.Network]:
    written = bndsl.load(EXAMPLES / "khepera_symbolic.bn")
    recharge = written.behavior_index("recharge_battery")
    behaviors = list(written.behaviors)
    behaviors[recharge] = dataclasses.replace(behaviors[recharge], add_sensors=(), add_goals=())
    return {"as written": written, "full tree": dataclasses.replace(written, behaviors=tuple(behaviors))}


def time_decision(network: ir.Network, breadth: int, depth: int, transpositions: bool,
                  budget: float = 0.6, repeats: int = 7) -> tuple[float, SearchTree]:
    """Best seconds of up to ``repeats`` builds (fewer when one build exceeds ``budget``)."""
    interpreter = Interpreter(network)
    planner = Planner(interpreter, SymbolicModel(interpreter, network.init),
                      ir.Plan(breadth=breadth, depth=depth, transpositions=transpositions))
    state = interpreter.initial_state()
    best, tree = float("inf"), None
    for _ in range(repeats):
        started = time.perf_counter()
        tree = planner.build(state)
        elapsed = time.perf_counter() - started
        best = min(best, elapsed)
        if elapsed > budget:
            break
    return best, tree


def decision_table(networks: dict[str, ir.Network]) -> float:
    print("breadth 2 / depth 8 decision from the start state (best of 7)")
    print(f"{'model':<12} {'table':<6} {'nodes':>6} {'expanded':>9} {'hits':>5} {'ms':>8} {'nodes/s':>9}")
    worst = 0.0
    for label, network in networks.items():
        for transpositions in (False, True):
            seconds, tree = time_decision(network, 2, 8, transpositions)
            worst = max(worst, seconds * 1000)
            print(f"{label:<12} {'on' if transpositions else 'off':<6} {tree.nodes:>6} {tree.expanded:>9} "
                  f"{tree.transposition_hits:>5} {seconds * 1000:>8.2f} {tree.nodes / seconds:>9.0f}")
    verdict = "met" if worst < TARGET_MS else "NOT met"
    print(f"target: b2/d8 decision < {TARGET_MS:.0f} ms: {verdict} (slowest {worst:.2f} ms)")
    return worst


def growth_table(network: ir.Network, max_nodes: int = 6000) -> None:
    depths = (4, 6, 8, 10)
    print()
    print("growth, full tree: ms per decision (nodes), transposition table off / on")
    print(f"{'breadth':>7} " + " ".join(f"{'depth ' + str(d):>22}" for d in depths))
    for breadth in (1, 2, 3, 4):
        cells = []
        previous = None
        ratios = []
        for depth in depths:
            off, tree = time_decision(network, breadth, depth, False)
            if tree.nodes > max_nodes:
                cells.append(f"{'(' + str(tree.nodes) + ' nodes)':>22}")
                continue
            on, _ = time_decision(network, breadth, depth, True)
            cells.append(f"{off * 1000:>8.1f}/{on * 1000:<6.1f}({tree.nodes:>5})")
            if previous:
                ratios.append(off / previous)
            previous = off
        ratio = " ".join(f"x{r:.1f}" for r in ratios)
        print(f"{breadth:>7} " + " ".join(cells) + (f"   per +2 depth: {ratio}" if ratio else ""))


def examples_table() -> None:
    print()
    print("the examples' own plan settings, decision from `init` (best of 7)")
    print(f"{'example':<18} {'b/d':>5} {'nodes':>6} {'ms off':>8} {'ms on':>8} {'hits':>5}")
    for name in ("chain", "two_handed_robot", "blocks_world", "khepera_symbolic"):
        network = bndsl.load(EXAMPLES / f"{name}.bn")
        plan = network.plan or ir.Plan()
        off, tree = time_decision(network, plan.breadth, plan.depth, False)
        on, shared = time_decision(network, plan.breadth, plan.depth, True)
        print(f"{name:<18} {plan.breadth:>2}/{plan.depth:<2} {tree.nodes:>6} {off * 1000:>8.2f} "
              f"{on * 1000:>8.2f} {shared.transposition_hits:>5}")


def selections(record) -> str:
    """A run's selections to reach every goal, or why it did not."""
    return str(record.selections) if record.achieved else f"fails ({record.stop} {record.ticks})"


def comparison_table(max_ticks: int = 100) -> None:
    """Selections to reach every goal: the network alone, the planner with the default
    (lexicographic) score and with `score = paper`, against the breadth-first optimum.
    Printed as Markdown: spec/planner.md and the README carry this table."""
    from bndsl.runtime.runner import run
    from bndsl.runtime.worlds.symbolic import SymbolicWorld, shortest_plan

    print()
    print(f"selections to reach every goal (symbolic worlds; the examples' breadth/depth; fails = not within {max_ticks} ticks)")
    print()
    print("| example | b/d | optimum (BFS) | network alone | plan, default, sequence | plan, default, first "
          "| plan, paper, sequence | plan, paper, first |")
    print("|---|---|---|---|---|---|---|---|")
    for name in ("chain", "two_handed_robot", "blocks_world", "khepera_symbolic"):
        network = bndsl.load(EXAMPLES / f"{name}.bn")
        plan = network.plan or ir.Plan()
        best = shortest_plan(Interpreter(network), network.init)
        cells = [str(len(best)) if best is not None else "none",
                 selections(run(network, SymbolicWorld(network), max_ticks=max_ticks))]
        for score in (None, "paper"):
            for execute in ("sequence", "first"):
                changed = dataclasses.replace(plan, score=score, execute=execute)
                cells.append(selections(run(network, SymbolicWorld(network), planning=True, plan=changed,
                                            max_ticks=max_ticks)))
        print(f"| {name} | {plan.breadth}/{plan.depth} | " + " | ".join(cells) + " |")


def robot_sweep(max_ticks: int = 100) -> None:
    """The two-handed robot over breadth 2-3 and depth 4-8, both scores, both execute modes."""
    from bndsl.runtime.runner import run
    from bndsl.runtime.worlds.symbolic import SymbolicWorld

    network = bndsl.load(EXAMPLES / "two_handed_robot.bn")
    depths = (4, 5, 6, 7, 8)
    for execute in ("sequence", "first"):
        print()
        print(f"two_handed_robot, execute = {execute}: selections, default score / paper score "
              f"(optimum 6, network alone 7; fails = not within {max_ticks} ticks)")
        print()
        print("| breadth | " + " | ".join(f"depth {d}" for d in depths) + " |")
        print("|---|" + "---|" * len(depths))
        for breadth in (2, 3):
            cells = []
            for depth in depths:
                pair = []
                for score in (None, "paper"):
                    plan = ir.Plan(breadth=breadth, depth=depth, score=score, execute=execute)
                    record = run(network, SymbolicWorld(network), planning=True, plan=plan, max_ticks=max_ticks)
                    pair.append(str(record.selections) if record.achieved else "fails")
                cells.append(" / ".join(pair))
            print(f"| {breadth} | " + " | ".join(cells) + " |")


def main() -> int:
    networks = khepera_networks()
    decision_table(networks)
    growth_table(networks["full tree"])
    examples_table()
    comparison_table()
    robot_sweep()
    return 0


if __name__ == "__main__":
    sys.exit(main())
