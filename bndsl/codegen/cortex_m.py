"""The bare-metal Cortex-M target: the network, a harness with its inputs compiled in, start-up.

`bnc compile FILE -o DIR --target cortex-m` writes, beside ``NAME.h`` and ``NAME.c``,
``harness.c`` (runs the network over a table of inputs and prints each tick's trace, its
numbers as IEEE bits, through semihosting), ``cortex_m_startup.c`` (vector table, reset,
semihosting) and ``cortex_m.ld`` (the memory of QEMU's MPS2 boards).  The harness needs no
C library and no heap: what the network computes is all that runs.  The input rows come
converted and checked (the interpreter's input rules, in the command line); this module
only prints them as exact C literals.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, Sequence

from bndsl import ir
from bndsl.codegen.numbers import c_double

FILES = {"harness.c": "harness_cortex_m.c.j2", "cortex_m_startup.c": "cortex_m_startup.c.j2",
         "cortex_m.ld": "cortex_m.ld.j2"}


@dataclass(frozen=True)
class InputTable:
    """The harness's ticks: every input element as a C literal per tick, and the counts
    each tick sets (a row per tick, -1 where it sets none; None when no tick sets any)."""

    values: list[list[str]]
    counts: list[list[int]] | None
    values_per_tick: int

    @property
    def ticks(self) -> int:
        return len(self.values)


def input_table(network: ir.Network, rows: Sequence[tuple[Sequence[float], Mapping[int, int]]]) -> InputTable:
    """The table of ``rows``: (one double per input element in declaration order, the
    state-proposition counts that tick sets by sensor index).  No rows: one tick of zeros."""
    width = sum(i.type.size or 1 for i in network.inputs)
    rows = list(rows) or [([0.0] * width, {})]
    for values, _ in rows:
        if len(values) != width:
            raise ValueError(f"an input row has {len(values)} values, the network {width}")
    values = [[c_double(v) for v in row] or ["0.0"] for row, _ in rows]
    counts = None
    if any(overrides for _, overrides in rows):
        counts = [[overrides.get(s, -1) for s in range(len(network.sensors))] for _, overrides in rows]
    return InputTable(values, counts, max(width, 1))
