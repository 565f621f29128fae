"""The registry of execution backends: the one place that lists them.

A backend turns a checked network and a sequence of input mappings into trace records
(`runtime.trace`), so `bnc step --backend NAME` and the conformance runner
(`tests/test_conformance.py`) treat every backend alike.  An entry is
``"module:function"``, imported only when used; the function is called as
``function(network, records, rule, engine, real) -> iterator of trace records`` with records
already checked by the Python interpreter's input validation.  ``engine`` forces one of the
backend's `ENGINES` (None: the backend chooses by the network's size), so every variant
can be run by name whatever the network; ``real`` is the precision (`bndsl.reals`, None:
double), which only the variants in `tick_backend.FLOAT_ENGINES` honour.  A backend module may define
``available() -> bool`` (e.g. "a C compiler is installed"); a backend whose module does
not exist yet, or whose `available()` is false, is reported as unavailable and the
conformance runner skips it.

To add a backend: add its entry here, and its engines and tick backend in
`runtime.tick_backend`.
"""

from __future__ import annotations

import importlib
from typing import Any, Callable, Iterable, Iterator, Mapping

from bndsl.runtime.tick_backend import ENGINE_NAMES, ENGINES, check_engine

__all__ = ["BACKENDS", "ENGINES", "ENGINE_NAMES", "BackendUnavailable", "backend", "check_engine",
           "trace_lines", "unavailable_reason"]

BACKENDS: dict[str, str] = {
    "py": "bndsl.runtime.trace:run_trace",
    "c": "bndsl.runtime.c_backend:run_trace",
}

TraceRunner = Callable[..., Iterator[dict[str, Any]]]


class BackendUnavailable(Exception):
    """The backend is registered but cannot run here (one-line reason)."""


def backend(name: str) -> TraceRunner:
    """The trace runner of backend ``name``; `BackendUnavailable` when it cannot run."""
    if name not in BACKENDS:
        raise BackendUnavailable(f"unknown backend `{name}` (expected one of {', '.join(BACKENDS)})")
    module_name, _, attribute = BACKENDS[name].partition(":")
    try:
        module = importlib.import_module(module_name)
    except ModuleNotFoundError as exc:
        if exc.name == module_name:
            raise BackendUnavailable(f"backend `{name}` is not built yet ({module_name} is missing)") from None
        raise
    runner = getattr(module, attribute, None)
    if runner is None:
        raise BackendUnavailable(f"backend `{name}`: {module_name} defines no `{attribute}`")
    check = getattr(module, "available", None)
    if check is not None and not check():
        reason = getattr(module, "unavailable_reason", lambda: "not available on this machine")()
        raise BackendUnavailable(f"backend `{name}`: {reason}")
    return runner


def trace_lines(name: str) -> TraceRunner:
    """Like `backend`, but the runner yields the trace's JSON lines (no newline), exactly
    as `trace.format_record` writes them: the C driver's lines pass through unparsed."""
    from bndsl.runtime.trace import format_record

    runner = backend(name)
    module = importlib.import_module(BACKENDS[name].partition(":")[0])
    return getattr(module, "run_trace_lines", None) or (
        lambda *args, **options: (format_record(record) for record in runner(*args, **options)))


def unavailable_reason(name: str) -> str | None:
    """Why backend ``name`` cannot run here, or None when it can."""
    try:
        backend(name)
    except BackendUnavailable as exc:
        return str(exc)
    return None
