"""Rule ebn's throughput beside mkc's in the same run: ticks per CPU second and their ratio.

Pairs: the Khepera program (examples/khepera.bn, mkc) and its extended-behavior-network
version (examples/khepera_ebn.bn) on the same random sensor readings; and a random network
of 1,000 behaviors (bench_interpreter.py's: 3 preconditions, 3 add entries, 1 delete entry
over 2,000 state propositions, a goal per 10 behaviors) under mkc, and the same lists under
ebn with 3 resources of 3 units, each behavior using one or two of them.  The random ticks
cycle through 200 drawn truth patterns (Khepera's through 2,000 readings), and both rules
keep what a pattern alone fixes in a cache (mkc its links, ebn its executabilities, link
factors and carrying entries), so the interpreter ticks once through the cycle before it is
timed and the figures are the steady state; what ebn must still do per tick is its per-goal
spread.  Interpreter:
each network's default engine (the generated kernels for Khepera, numpy for 1,000
behaviors).  C: the generated driver, when a C compiler is installed and the C backend has
an ebn engine.

Target (issue 13): ebn at least half of mkc's ticks/s on each pair.  A second table keeps
the random network's lists and resources and varies its number of goals G (1, 3, 10 and
the headline's 100), interpreter and C: ebn carries one activation per behavior and goal,
so its round costs about G times the link entries where mkc's costs the entries once; the
table shows where the ratio falls, with each rule's rounds per tick.  Run:
``python benchmarks/bench_ebn.py`` (``--quick`` for a short run).
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import tempfile
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))

import bndsl  # noqa: E402
from bndsl import ir, rules  # noqa: E402
from bench_interpreter import (count_arrays, interpreter_rate, khepera_inputs, random_counts,  # noqa: E402
                               random_network)
from bndsl.runtime.interpreter import Interpreter  # noqa: E402

RESOURCES = 3
UNITS = 3


def random_ebn_network(n_behaviors: int, seed: int = 0) -> ir.Network:
    """`random_network`'s lists under rule ebn, each behavior using 1 or 2 of 3 resources."""
    base = random_network(n_behaviors, seed)
    rng = np.random.default_rng(seed + 1)
    behaviors = []
    for behavior in base.behaviors:
        used = sorted(rng.choice(RESOURCES, size=int(rng.integers(1, 3)), replace=False).tolist())
        behaviors.append(dataclasses.replace(behavior, uses=tuple((r, int(rng.integers(1, UNITS + 1))) for r in used)))
    params = ir.Params(rule="ebn", **{k: v for k, v in rules.get("ebn").defaults.items()})
    return dataclasses.replace(base, name=f"random_ebn{n_behaviors}", params=params, behaviors=tuple(behaviors),
                               resources=tuple(ir.Resource(f"r{i}", UNITS) for i in range(RESOURCES)))


GOAL_COUNTS = (1, 3, 10)
"""The goal counts of the second table besides the headline's (a goal per 10 behaviors)."""


def with_goals(network: ir.Network, n_goals: int) -> ir.Network:
    """``network`` with only its first ``n_goals`` goals: the same behaviors, lists and
    resources, their entries naming the other goals dropped."""
    def kept(goals: tuple[int, ...]) -> tuple[int, ...]:
        return tuple(g for g in goals if g < n_goals)
    behaviors = tuple(dataclasses.replace(
        b, add_goals=kept(b.add_goals), del_goals=kept(b.del_goals),
        effects=tuple(e for e in b.effects if e.goal is None or e.goal < n_goals)) for b in network.behaviors)
    return dataclasses.replace(network, name=f"{network.name}_{n_goals}goals", goals=network.goals[:n_goals],
                               behaviors=behaviors)


def rounds_per_tick(network: ir.Network, records: list[dict]) -> float:
    """The mean number of rounds per tick over ``records`` (proposition counts), from the
    initial state."""
    interpreter = Interpreter(network)
    state = interpreter.initial_state()
    counts = count_arrays(network, records)
    return sum(interpreter.tick(state, {}, counts=c).rounds for c in counts) / len(counts)


def c_rate(network, records, budget: float, via_counts: bool, directory: Path) -> float | None:
    """Ticks/s of the generated C driver at -O2 (None when it cannot run here: no C compiler,
    or no C engine for the network's rule)."""
    from bndsl.runtime.backends import check_engine, unavailable_reason

    if unavailable_reason("c") is not None:
        return None
    try:
        check_engine("c", None, network.params.rule)
    except ValueError:
        return None
    import bench_c

    rows = bench_c.count_rows(network, records) if via_counts else bench_c.khepera_rows(records)
    n_inputs = 0 if via_counts else rows.shape[1]
    return bench_c.c_tick_rater(network, rows, n_inputs, directory)(budget, ("-O2",))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="short timing budgets")
    args = parser.parse_args(argv)
    budget = 0.5 if args.quick else 2.0
    khepera = bndsl.load(ROOT / "examples" / "khepera.bn")
    khepera_ebn = bndsl.load(ROOT / "examples" / "khepera_ebn.bn")
    readings = khepera_inputs(2000)
    mkc_random = random_network(1000)
    ebn_random = random_ebn_network(1000)
    truths = random_counts(mkc_random, 200)
    pairs = [
        ("khepera", khepera, khepera_ebn, readings, False),
        ("random-1000, 3 resources", mkc_random, ebn_random, truths, True),
    ]
    print(f"{'network':<28}{'backend':>8}{'mkc ticks/s':>14}{'ebn ticks/s':>14}{'ebn/mkc':>9}  target")
    directory = Path(tempfile.mkdtemp(prefix="bench-ebn-"))
    headline = {}
    for name, mkc, ebn, records, via_counts in pairs:
        for backend in ("py", "c"):
            if backend == "py":
                rates = [interpreter_rate(n, records, budget, via_counts=via_counts, warm=True) for n in (mkc, ebn)]
            else:
                rates = [c_rate(n, records, budget, via_counts, directory) for n in (mkc, ebn)]
            headline[backend] = rates     # the last pair's: the random network's
            print(f"{name:<28}{backend:>8}{_cells(rates)}  >= 0.5")
    print("\nrandom-1000, 3 resources, by number of goals G (ebn's state is B x G per-goal activations)")
    print(f"{'':>8}{'py':>37}{'c':>37}")
    print(f"{'goals':>8}" + f"{'mkc ticks/s':>14}{'ebn ticks/s':>14}{'ebn/mkc':>9}" * 2
          + f"{'mkc rounds':>12}{'ebn rounds':>12}")
    for n_goals in GOAL_COUNTS + (len(ebn_random.goals),):
        mkc, ebn = with_goals(mkc_random, n_goals), with_goals(ebn_random, n_goals)
        if n_goals == len(ebn_random.goals):
            rates = headline      # the headline rows, measured above
        else:
            rates = {"py": [interpreter_rate(n, truths, budget, via_counts=True, warm=True) for n in (mkc, ebn)],
                     "c": [c_rate(n, truths, budget, True, directory) for n in (mkc, ebn)]}
        rounds = [rounds_per_tick(n, truths) for n in (mkc, ebn)]
        print(f"{n_goals:>8}{_cells(rates['py'])}{_cells(rates['c'])}{rounds[0]:>12.2f}{rounds[1]:>12.2f}")
    return 0


def _cells(rates: list[float | None]) -> str:
    """Two rates and their ratio (``-`` where a rate is missing) in the tables' columns."""
    cells = [f"{r:,.0f}" if r else "-" for r in rates]
    ratio = f"{rates[1] / rates[0]:.2f}" if all(rates) else "-"
    return f"{cells[0]:>14}{cells[1]:>14}{ratio:>9}"


if __name__ == "__main__":
    sys.exit(main())
