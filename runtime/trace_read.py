"""Reading traces back: one file, or every trace of a run directory.

A trace is JSON Lines (`runtime.trace`).  Its first record is a header when the trace was
written by this version; a trace without one (written before headers, or by a tool that
only writes tick records) still loads, and `synthesized_header` stands in for the header
from what its tick records name (the behaviors, in the order of their activations).
"""

from __future__ import annotations

import json
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from bndsl.runtime.trace import HEADER, TRACE_FORMAT, record_kind

MAX_LINE_CHARS = 64 << 20
"""One trace line holds at most 64 MiB (a best-first search tree's record is the longest)."""


class TraceError(ValueError):
    """A trace that cannot be read: the message names the file and line."""


@dataclass
class LoadedTrace:
    name: str
    records: list[dict[str, Any]]

    @property
    def header(self) -> dict[str, Any]:
        if self.records and record_kind(self.records[0]) == HEADER:
            return self.records[0]
        return synthesized_header(self.records)

    def ticks(self) -> list[dict[str, Any]]:
        return [r for r in self.records if record_kind(r) == "tick"]

    def trees(self) -> dict[int, dict[str, Any]]:
        return {r["decision"]: r for r in self.records if record_kind(r) == "tree"}


def synthesized_header(records: list[dict[str, Any]]) -> dict[str, Any]:
    first = next((r for r in records if record_kind(r) == "tick"), None)
    names = list(first["activation"]) if first else []
    return {"record": HEADER, "format": TRACE_FORMAT, "synthesized": True, "command": None,
            "network": {"network": "(no header)", "params": {}, "sensors": [], "goals": [],
                        "behaviors": [{"name": n, "pre": [], "add": [], "del": []} for n in names], "links": []},
            "network_sha256": None, "run": {}, "scene": None}


def read_trace(path: str | Path) -> LoadedTrace:
    """The records of the trace at ``path``; `TraceError` for unreadable files and lines,
    and for records without the fields the viewer reads (`check_record`)."""
    path = Path(path)
    records: list[dict[str, Any]] = []
    try:
        with open(path, encoding="utf-8-sig") as stream:
            number, scene = 0, None
            while line := stream.readline(MAX_LINE_CHARS + 1):
                number += 1
                if len(line) > MAX_LINE_CHARS:
                    raise TraceError(f"{path}:{number}: the line is longer than {MAX_LINE_CHARS} characters")
                if not line.strip():
                    continue
                record = _parse(line, f"{path}:{number}")
                kind = record_kind(record)
                if kind == HEADER and number != 1 and records:
                    raise TraceError(f"{path}:{number}: a header record after the first line")
                if kind not in (HEADER, "tree", "tick"):
                    raise TraceError(f"{path}:{number}: unknown record kind `{kind}`")
                problem = check_record(record, scene)
                if kind == HEADER:
                    scene = record.get("scene")
                if problem:
                    raise TraceError(f"{path}:{number}: not a trace record as bndsl writes it: {problem}")
                records.append(record)
    except OSError as exc:
        raise TraceError(f"cannot read `{path}`: {exc.strerror or exc}") from None
    except UnicodeDecodeError:
        raise TraceError(f"{path}: not valid UTF-8") from None
    return LoadedTrace(path.name, records)


def _refuse_constant(name: str):
    raise ValueError(f"`{name}` is not JSON (a trace writes non-finite numbers as strings, \"{name}\")")


def _parse(line: str, where: str) -> dict[str, Any]:
    try:
        record = json.loads(line, parse_constant=_refuse_constant)
    except json.JSONDecodeError as exc:
        raise TraceError(f"{where}: malformed JSON: {exc.msg} (column {exc.colno})") from None
    except RecursionError:
        raise TraceError(f"{where}: values nest too deep") from None
    except ValueError as exc:               # a NaN token, or int() refusing thousands of digits
        text = str(exc) if str(exc).startswith("`") else f"a number has more than {sys.get_int_max_str_digits()} digits"
        raise TraceError(f"{where}: {text}") from None
    if not isinstance(record, dict):
        raise TraceError(f"{where}: expected a JSON object (a trace record)")
    return record


def _number(value: Any) -> bool:
    """A number as a trace writes it: a JSON number, or a non-finite one as a string."""
    return type(value) in (int, float) or value in ("NaN", "Infinity", "-Infinity")


def _names(value: Any) -> bool:
    return isinstance(value, list) and all(isinstance(v, str) for v in value)


_TICK_FIELDS = (("tick", lambda v: type(v) is int, "an integer"),
                ("activation", lambda v: isinstance(v, dict) and all(map(_number, v.values())),
                 "an object of numbers"),
                ("selected", lambda v: v is None or isinstance(v, str), "a behavior name or null"),
                ("theta", _number, "a number"),
                ("rounds", lambda v: type(v) is int, "an integer"))
_OPTIONAL_TICK_FIELDS = (("executable", _names, "a list of names"), ("running", _names, "a list of names"),
                         ("true", _names, "a list of names"),
                         ("thresholds", lambda v: isinstance(v, dict) and all(map(_number, v.values())),
                          "an object of numbers"),
                         ("outputs", lambda v: isinstance(v, dict), "an object"),
                         ("world", lambda v: isinstance(v, dict), "an object"))


def _world_problem(scene: Any, world: dict[str, Any]) -> str | None:
    """What the viewer cannot draw in a tick's world state for the header's ``scene``."""
    kind = scene.get("kind") if isinstance(scene, dict) else None
    if kind == "khepera":
        if not all(_number(world.get(name)) for name in ("x", "y", "heading", "battery")) or \
                not isinstance(world.get("ir"), list) or not all(map(_number, world["ir"])):
            return "a Khepera world state without numbers `x`, `y`, `heading`, `battery` and a list `ir`"
    agent = world.get("agent")
    if agent is not None and not (isinstance(agent, list) and len(agent) == 3 and all(type(v) is int for v in agent)):
        return "a grid world's `agent` is not [x, y, direction]"
    return None


def _tree_problem(record: dict[str, Any]) -> str | None:
    """A tree record whose nodes are not objects with lists of children (walked without
    recursion: a tree may be deep)."""
    if not isinstance(record.get("decision"), int) or not isinstance(record.get("tick"), int):
        return "a tree record without an integer `decision` and `tick`"
    pending = [record.get("root")]
    while pending:
        node = pending.pop()
        if not isinstance(node, dict) or not isinstance(node.get("children", []), list):
            return "a tree record whose nodes are not objects with a list of `children`"
        pending.extend(node.get("children", []))
    return None


def check_record(record: dict[str, Any], scene: Any = None) -> str | None:
    """What is wrong with ``record`` for the viewer (None: nothing): the tick fields it
    reads (a world state against the header's ``scene``), the header's network as `bnc
    graph --format json` prints it and its scene, and a tree's nodes."""
    kind = record_kind(record)
    if kind == "tick":
        for name, valid, what in _TICK_FIELDS:
            if name not in record:
                return f"no `{name}`"
            if not valid(record[name]):
                return f"`{name}` is not {what}"
        for name, valid, what in _OPTIONAL_TICK_FIELDS:
            if name in record and not valid(record[name]):
                return f"`{name}` is not {what}"
        if "world" in record:
            return _world_problem(scene, record["world"])
    elif kind == HEADER:
        network = record.get("network")
        if not isinstance(network, dict):
            return "the header's `network` is not an object"
        for part in ("sensors", "goals", "behaviors", "links"):
            items = network.get(part, [])
            if not isinstance(items, list) or not all(isinstance(i, dict) for i in items):
                return f"the network's `{part}` is not a list of objects"
        for part in ("sensors", "goals", "behaviors"):
            if not all(isinstance(i.get("name"), str) for i in network.get(part, [])):
                return f"one of the network's `{part}` has no name"
        for behavior in network.get("behaviors", []):
            if not all(_names(behavior.get(lists, [])) for lists in ("pre", "add", "del")):
                return f"behavior `{behavior['name']}` has a `pre`, `add` or `del` that is not a list of names"
        if not all(isinstance(link.get(end), str) for link in network.get("links", []) for end in ("type", "from", "to")):
            return "a link of the network has no `type`, `from` or `to` name"
        if not isinstance(record.get("scene"), (dict, type(None))):
            return "the header's `scene` is not an object or null"
    else:
        return _tree_problem(record)
    return None


def find_traces(directory: str | Path) -> list[Path]:
    """The traces of a run directory: its ``*.jsonl`` files and those of its ``traces/``
    folder, in name order."""
    directory = Path(directory)
    found = sorted(directory.glob("*.jsonl")) + sorted((directory / "traces").glob("*.jsonl"))
    return [p for p in found if p.is_file()]


def load(target: str | Path) -> list[LoadedTrace]:
    """The trace at ``target``, or every trace of the run directory ``target``."""
    target = Path(target)
    if target.is_dir():
        paths = find_traces(target)
        if not paths:
            raise TraceError(f"`{target}` holds no trace (*.jsonl, or traces/*.jsonl)")
        return [read_trace(p) for p in paths]
    return [read_trace(target)]
