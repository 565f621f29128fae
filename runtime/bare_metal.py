"""The bare-metal Cortex-M harness from the host's side: its input rows and its trace.

`bnc compile --target cortex-m` compiles a table of inputs into the harness
(`bndsl.codegen.cortex_m`); `input_rows` checks and converts ``bnc step``-style input
records for it with the interpreter's own rules, so a table the harness runs is one the
interpreter accepts.  The harness prints each tick with its numbers as IEEE bit patterns
(no decimal conversion on the target); `trace_records` turns those lines back into the
trace records of `bnc step`, whose JSON lines are then byte for byte comparable with the
interpreter's.
"""

from __future__ import annotations

import struct
from typing import Any, Iterable, Iterator, Mapping

from bndsl import ir, rules
from bndsl.runtime.interpreter import Interpreter
from bndsl.runtime.trace import json_number


def input_rows(network: ir.Network, records: Iterable[Mapping[str, Any]]) -> list[tuple[list[float], dict[int, int]]]:
    """Each record as (one double per input element in declaration order, the state-
    proposition counts it sets); `InputValueError` for a record the interpreter rejects."""
    interpreter = Interpreter(network)
    rows = []
    for record in records:
        values, counts = interpreter.convert_inputs(record)
        flat: list[float] = []
        for value in values:
            flat.extend(float(v) for v in value) if isinstance(value, tuple) else flat.append(float(value))
        rows.append((flat, counts))
    return rows


def _double(bits: str) -> float:
    return struct.unpack(">d", bytes.fromhex(bits))[0]


def trace_records(network: ir.Network, lines: Iterable[str]) -> Iterator[dict[str, Any]]:
    """The trace records of the harness's output ``lines`` (spec/c_backend.md section 11)."""
    names = [b.name for b in network.behaviors]
    outputs = network.outputs
    ebn = rules.is_ebn(network.params.rule)
    resources = [r.name for r in network.resources]
    for line in lines:
        if not line.strip():
            continue
        fields = line.split()
        tick, theta, rounds, selected, executable = fields[:5]
        numbers, running = fields[5:], None
        if ebn:              # the running set after the outputs, then the thresholds
            at = len(names) + len(outputs) + 5
            numbers = fields[5:at] + fields[at + 1:]
            running = [] if fields[at:at + 1] == ["-"] else [names[int(k)] for k in fields[at].split(",")]
        numbers = [_double(f) for f in numbers]
        if len(executable) != len(names) or len(numbers) != len(names) + len(outputs) + ebn * len(resources):
            raise ValueError(f"harness line does not fit network `{network.name}`: {line[:80]}")
        activation, values = numbers[:len(names)], numbers[len(names):len(names) + len(outputs)]
        chosen = int(selected)
        record = {
            "tick": int(tick),
            "theta": _double(theta),
            "rounds": int(rounds),
            "activation": dict(zip(names, activation)),
            "executable": [n for n, flag in zip(names, executable) if flag == "1"],
            "selected": None if chosen < 0 else names[chosen],
            "outputs": {o.name: (value != 0.0 if o.type.base == ir.BOOL else json_number(value))
                        for o, value in zip(outputs, values)},
        }
        if ebn:
            record["running"] = running
            record["thresholds"] = dict(zip(resources, numbers[len(names) + len(outputs):]))
        yield record

