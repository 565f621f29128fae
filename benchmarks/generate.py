"""Generated `.bn` networks for benchmarks: N behaviors over 2N propositions.

Each behavior has 3 preconditions, 3 adds and 1 delete drawn from a seeded generator,
and every 10th proposition is also a goal, so the sizes match the issue's benchmark
networks and the text exercises every stage of the front end.
"""

from __future__ import annotations

import random


def random_network_source(behaviors: int, seed: int = 0) -> str:
    rng = random.Random(seed)
    propositions = 2 * behaviors
    lines = [f"network random_{behaviors}", "", "input x[4] : real", ""]
    for p in range(propositions):
        kind = p % 3
        if kind == 0:
            lines.append(f"sensor p{p}")
        elif kind == 1:
            lines.append(f"sensor p{p} = x[{p % 4}] > {rng.randint(0, 100)}")
        else:
            lines.append(f"sensor p{p} = x[{p % 4}] + x[{(p + 1) % 4}] < {rng.randint(0, 200)} or p{p - 2}")
    goals = list(range(0, propositions, 10))
    for p in goals:
        lines.append(f"goal p{p}")
    lines.append("init { " + ", ".join(f"p{p}" for p in range(0, propositions, 21)) + " }")
    for b in range(behaviors):
        chosen = rng.sample(range(propositions), 7)
        pre, add, dele = chosen[:3], chosen[3:6], chosen[6:]
        lines.append(f"behavior b{b} {{")
        lines.append("    pre " + ", ".join(f"p{p}" for p in pre))
        lines.append("    add " + ", ".join(f"p{p}" for p in add))
        lines.append("    del " + ", ".join(f"p{p}" for p in dele))
        lines.append("}")
    return "\n".join(lines) + "\n"
