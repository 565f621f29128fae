"""Reading traces back: one file, or every trace of a run directory.

A trace is JSON Lines (`runtime.trace`).  Its first record is a header when the trace was
written by this version; a trace without one (written before headers, or by a tool that
only writes tick records) still loads, and `synthesized_header` stands in for the header
from what its tick records name (the behaviors, in the order of their activations).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from bndsl.runtime.trace import HEADER, TRACE_FORMAT, record_kind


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
    """The records of the trace at ``path``; `TraceError` for unreadable files and lines."""
    path = Path(path)
    records: list[dict[str, Any]] = []
    try:
        with open(path, encoding="utf-8") as stream:
            for number, line in enumerate(stream, start=1):
                if not line.strip():
                    continue
                try:
                    record = json.loads(line)
                except json.JSONDecodeError as exc:
                    raise TraceError(f"{path}:{number}: malformed JSON: {exc.msg} (column {exc.colno})") from None
                if not isinstance(record, dict):
                    raise TraceError(f"{path}:{number}: expected a JSON object (a trace record)")
                kind = record_kind(record)
                if kind == HEADER and number != 1 and records:
                    raise TraceError(f"{path}:{number}: a header record after the first line")
                if kind == "tick" and not isinstance(record.get("activation"), dict):
                    raise TraceError(f"{path}:{number}: not a trace record (no `activation` object)")
                if kind not in (HEADER, "tree", "tick"):
                    raise TraceError(f"{path}:{number}: unknown record kind `{kind}`")
                records.append(record)
    except OSError as exc:
        raise TraceError(f"cannot read `{path}`: {exc.strerror or exc}") from None
    except UnicodeDecodeError:
        raise TraceError(f"{path}: not valid UTF-8") from None
    return LoadedTrace(path.name, records)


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
