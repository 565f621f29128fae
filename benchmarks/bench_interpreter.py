"""Interpreter throughput: ticks per second, against the scalar oracle in the same run.

Networks: the Khepera program (examples/khepera.bn, random sensor readings) and random
networks of 100, 1,000 and 10,000 behaviors, each behavior with 3 preconditions, 3 add
entries and 1 delete entry over twice as many state propositions, plus one goal per 10
behaviors naming a proposition.  Every tick draws fresh random proposition truths, so
the link structure changes every tick and nothing is served from the pattern cache:
the large-network figures are the worst case.

Targets (issue 3): Khepera >= 20,000 ticks/s; 10,000 behaviors >= 200 ticks/s;
>= 50x the scalar oracle at 1,000 behaviors.  Run: ``python benchmarks/bench_interpreter.py``
(``--quick`` for a short run).
"""

from __future__ import annotations

import argparse
import random
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))     # the oracle lives with the tests

import bndsl  # noqa: E402
from bndsl import ir  # noqa: E402
from oracle import Oracle  # noqa: E402
from bndsl.runtime.interpreter import Interpreter  # noqa: E402
from timing import rate  # noqa: E402


def khepera_inputs(n: int, seed: int = 1) -> list[dict]:
    rng = random.Random(seed)
    return [{"ir": [rng.uniform(0, 1023) for _ in range(8)], "light": [rng.uniform(50, 500) for _ in range(8)],
             "battery": rng.uniform(0, 1000), "light_dist": rng.uniform(0, 1400), "in_area": rng.random() < 0.2}
            for _ in range(n)]


def random_network(n_behaviors: int, seed: int = 0, rule: str = "mkc") -> ir.Network:
    """The issue's random network: 3 pre, 3 add, 1 delete over 2N state propositions."""
    rng = np.random.default_rng(seed)
    n_props = 2 * n_behaviors
    sensors = tuple(ir.Sensor(f"p{i}", None) for i in range(n_props))
    goal_props = rng.choice(n_props, size=max(1, n_behaviors // 10), replace=False).tolist()
    goal_of = {p: j for j, p in enumerate(goal_props)}
    goals = tuple(ir.Goal(f"p{p}", None, p) for p in goal_props)
    behaviors = []
    for k in range(n_behaviors):
        chosen = rng.choice(n_props, size=7, replace=False).tolist()
        pre, add, delete = tuple(chosen[:3]), tuple(chosen[3:6]), (chosen[6],)
        behaviors.append(ir.Behavior(
            f"b{k}", pre, add, delete,
            tuple(goal_of[p] for p in add if p in goal_of), tuple(goal_of[p] for p in delete if p in goal_of), ()))
    return ir.Network(f"random{n_behaviors}", "<bench>", ir.Params(rule=rule), None, (), (), sensors, goals,
                      tuple(behaviors), tuple([0] * n_props), ())


def random_counts(network: ir.Network, n: int, seed: int = 2) -> list[dict]:
    """Input mappings setting every state proposition (true with probability 1/2)."""
    rng = np.random.default_rng(seed)
    names = [s.name for s in network.sensors]
    table = rng.random((n, len(names))) < 0.5
    return [dict(zip(names, row.tolist())) for row in table]




def count_arrays(network, records: list[dict]) -> list[np.ndarray]:
    """Each record's true propositions as the counts array hosts pass to `tick`."""
    index = {s.name: i for i, s in enumerate(network.sensors)}
    arrays = []
    for record in records:
        counts = np.zeros(len(network.sensors), dtype=np.int64)
        counts[[index[k] for k, v in record.items() if v]] = 1
        arrays.append(counts)
    return arrays


def interpreter_rate(network, records, budget, engine=None, via_counts=False, warm=False) -> float:
    """Ticks/s of the interpreter; ``via_counts`` hands the proposition counts as an
    array (how worlds and the planner call it) instead of a name -> value mapping;
    ``warm`` ticks once through ``records`` before timing (a steady state: every pattern
    a repeating cycle holds is then in the engine's cache)."""
    it = Interpreter(network, engine=engine)
    state = it.initial_state()
    if via_counts:   # the host hands counts directly (the planner's and worlds' path)
        arrays = count_arrays(network, records)
        for counts in arrays if warm else ():
            it.tick(state, {}, counts=counts)
        return rate(lambda c: it.tick(state, {}, counts=c), arrays, budget)
    for record in records[:50]:
        it.tick(state, record)    # warm the pattern cache, as a running robot would
    return rate(lambda r: it.tick(state, r), records, budget)


def oracle_rate(network, records, budget) -> float:
    oracle = Oracle(network)
    state = oracle.initial_state()
    return rate(lambda r: oracle.tick(state, r), records, budget)


def planner_node_rate(network, records, budget) -> float:
    """One tree-node expansion as the planner does it: spread, then two successors."""
    it = Interpreter(network)
    root = it.initial_state()

    def expand(record):
        spread = it.spread(root, record)
        for b in np.flatnonzero(spread.executable)[:2].tolist():
            it.successor(root, spread, b)

    return rate(expand, records, budget)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="short timing budgets")
    args = parser.parse_args(argv)
    budget = 0.5 if args.quick else 2.0
    rows = []
    khepera = bndsl.load(ROOT / "examples" / "khepera.bn")
    records = khepera_inputs(2000)
    fast = interpreter_rate(khepera, records, budget)
    rows.append(("khepera (compiled loop)", 4, fast, oracle_rate(khepera, records, budget), ">= 20,000"))
    rows.append(("khepera (numpy loop)", 4, interpreter_rate(khepera, records, budget, engine="numpy"), None, ""))
    rows.append(("khepera planner node", 4, planner_node_rate(khepera, records, budget), None, "nodes/s"))
    for size, target in ((100, ""), (1000, ">= 50x oracle"), (10000, ">= 200")):
        network = random_network(size)
        records = random_counts(network, 40 if size >= 10000 else 200)
        mine = interpreter_rate(network, records, budget, via_counts=True)
        if size <= 1000:
            reference = oracle_rate(network, records[:3], budget if size <= 100 else 0.0)
        else:
            reference = None  # the O(N^2) oracle needs minutes per tick at this size
        rows.append((f"random-{size}", size, mine, reference, target))
        if size == 1000:
            maes = random_network(size, rule="maes89")
            rows.append(("random-1000 (maes89)", size, interpreter_rate(maes, records, budget, via_counts=True),
                         None, ""))
    print(f"{'network':<26}{'behaviors':>10}{'ticks/s':>14}{'oracle ticks/s':>16}{'ratio':>9}  target")
    for name, size, mine, reference, target in rows:
        ref = f"{reference:,.1f}" if reference else "-"
        ratio = f"{mine / reference:,.0f}x" if reference else "-"
        print(f"{name:<26}{size:>10,}{mine:>14,.0f}{ref:>16}{ratio:>9}  {target}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
