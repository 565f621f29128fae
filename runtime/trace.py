"""Trace records: the JSON Lines of `bnc step`, `bnc run --trace` and `bnc experiment`.

A trace describes itself: its first line is a *header* record (`header_record`: the
checked network as `bnc graph --format json` gives it, with that text's SHA-256, and the
world's static scene when there is a world), then one *tick* record per tick; a planned
run adds a *tree* record for every decision (`runtime.trace_tree`) before the tick it
planned.  Header and tree records carry a ``record`` key naming their kind; a tick record
has none, so a trace written before headers existed is still a valid trace (with no
header) and every tick line is exactly what it was.

A tick record's keys, in this order: ``tick``, ``theta``, ``rounds``, ``activation``
(behavior name -> value after spreading, before the winner's reset), ``executable``
(names, declaration order), ``selected`` (name or null), ``outputs`` (name -> value);
under rule `ebn` then ``running`` (every behavior that ran, in grant order; ``selected``
is the first) and ``thresholds`` (resource name -> the threshold the last round used).
`spec/trace.schema.json` is the schema.  Lines are ``json.dumps`` with its default
separators, so floats are Python's shortest round-trip ``repr`` and the same run always
gives the same bytes.  JSON has no nan or infinity: a non-finite real output is written
as the string ``"NaN"``, ``"Infinity"`` or ``"-Infinity"``.

Trace sinks share one small interface (`TraceSink`: ``write(record)``, ``flush()``),
after BehaviorTree.CPP's loggers, so `bnc step`, `bnc run --trace` and tests can swap them.
"""

from __future__ import annotations

import json
import math
from typing import IO, Any, Iterable, Iterator, Mapping, Protocol

from bndsl import ir
from bndsl.runtime.interpreter import Interpreter, TickResult

TRACE_KEYS = ("tick", "theta", "rounds", "activation", "executable", "selected", "outputs")
EBN_KEYS = ("running", "thresholds")
"""The keys a tick record of rule `ebn` adds after `TRACE_KEYS`."""
TRACE_FORMAT = "bndsl-trace"
TRACE_VERSION = 1
HEADER = "header"
TREE = "tree"


def header_record(network: ir.Network, command: str, run: Mapping[str, Any] | None = None,
                  scene: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """The first record of a trace: what ran (``network`` and its digest), by which
    ``command`` with which settings (``run``), and the world's static ``scene``."""
    from bndsl.exporters import graph_json_text, network_digest

    text = graph_json_text(network)
    return {
        "record": HEADER,
        "format": TRACE_FORMAT,
        "version": TRACE_VERSION,
        "command": command,
        "network": json.loads(text),
        "network_sha256": network_digest(text),
        "run": dict(run or {}),
        "scene": None if scene is None else dict(scene),
    }


def record_kind(record: Mapping[str, Any]) -> str:
    """``header``, ``tree`` or ``tick`` (a record without a ``record`` key)."""
    return record.get("record", "tick")


def json_number(value: float) -> float | str:
    """``value`` as JSON can hold it: finite floats as they are, others as strings."""
    if math.isfinite(value):
        return value
    if value != value:
        return "NaN"
    return "Infinity" if value > 0 else "-Infinity"


def trace_record(interpreter: Interpreter, result: TickResult) -> dict[str, Any]:
    """The trace record of one committed tick."""
    names = interpreter.behavior_names
    outputs = {name: (value if isinstance(value, bool) else json_number(value))
               for name, value in result.outputs.items()}
    record = {
        "tick": result.tick,
        "theta": float(result.theta),
        "rounds": result.rounds,
        "activation": dict(zip(names, result.activation.tolist())),
        "executable": [names[i] for i in result.executable.nonzero()[0].tolist()],
        "selected": None if result.selected is None else names[result.selected],
        "outputs": outputs,
    }
    running = getattr(result, "running", None)
    if running is not None:      # rule ebn: every behavior that ran, and the resources' thresholds
        record["running"] = [names[i] for i in running]
        record["thresholds"] = dict(zip(interpreter.resource_names, result.thresholds.tolist()))
    return record


def format_record(record: Mapping[str, Any]) -> str:
    """One trace line (no newline)."""
    return json.dumps(record, allow_nan=False)


def run_trace(network: ir.Network, records: Iterable[Mapping[str, Any]],
              rule: str | None = None, engine: str | None = None, real: str | None = None) -> Iterator[dict[str, Any]]:
    """The Python backend: trace records of ``network`` run on ``records`` (input mappings),
    by ``engine`` (``numpy`` or ``compiled``; None: by the network's size) in precision
    ``real`` (None: double)."""
    interpreter = Interpreter(network, rule, engine=engine, real=real)
    state = interpreter.initial_state()
    for inputs in records:
        yield trace_record(interpreter, interpreter.tick(state, inputs))


class TraceSink(Protocol):
    """Where trace records go."""

    def write(self, record: Mapping[str, Any]) -> None: ...

    def flush(self) -> None: ...


class JsonLinesSink:
    """Writes each record as one JSON line to a text stream."""

    def __init__(self, stream: IO[str]):
        self.stream = stream

    def write(self, record: Mapping[str, Any]) -> None:
        self.stream.write(format_record(record) + "\n")

    def flush(self) -> None:
        self.stream.flush()


class ListSink:
    """Keeps the records (tests, and tools that post-process a run)."""

    def __init__(self) -> None:
        self.records: list[dict[str, Any]] = []

    def write(self, record: Mapping[str, Any]) -> None:
        self.records.append(dict(record))

    def flush(self) -> None:
        pass


class PrettySink:
    """A per-tick table for people (``bnc step --pretty``), after py_trees' tree view:
    one row per behavior with an executable mark, its activation as a number and a bar,
    the threshold as ``┆`` on the bar's scale, and ``▶`` at the one that ran."""

    BAR = 32

    def __init__(self, stream: IO[str], interpreter: Interpreter | None = None):
        self.stream = stream

    def write(self, record: Mapping[str, Any]) -> None:
        self.stream.write(render_pretty(record, self.BAR) + "\n")

    def flush(self) -> None:
        self.stream.flush()


def render_pretty(record: Mapping[str, Any], width: int = 32) -> str:
    """One tick for people (`bnc step --pretty`): under rule ebn every behavior that ran is
    marked and the header line names the running set and the resource thresholds."""
    activation: dict[str, float] = record["activation"]
    executable = set(record["executable"])
    theta = record["theta"]
    selected = record["selected"]
    scale = max([theta, *activation.values()]) or 1.0
    name_width = max([len(n) for n in activation] + [4])
    mark_at = min(width - 1, int(round(theta / scale * width)))
    running = record.get("running") or ([] if selected is None else [selected])
    ran = f"running: {' + '.join(running)}" if len(running) > 1 else \
        f"selected: {selected if selected is not None else '(none)'}"
    thresholds = "".join(f"  θ({name})={value:.4g}" for name, value in (record.get("thresholds") or {}).items())
    lines = [f"tick {record['tick']}  θ={theta:.4g}  rounds={record['rounds']}  {ran}{thresholds}"]
    for name, value in activation.items():
        filled = int(round(value / scale * width))
        bar = ["█" if i < filled else " " for i in range(width)]
        if bar[mark_at] == " ":
            bar[mark_at] = "┆"
        pointer = "▶" if name in running else " "
        check = "✓" if name in executable else "·"
        lines.append(f"  {pointer} {check} {name:<{name_width}} {value:10.4f} {''.join(bar).rstrip()}")
    outputs = "  ".join(f"{k}={_show(v)}" for k, v in record["outputs"].items())
    lines.append(f"    outputs: {outputs}" if outputs else "    outputs: (none)")
    return "\n".join(lines)


def _show(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    return str(value)
