"""bndsl: write, check, run, plan with and compile behavior networks.

The package has three layers, each importing only the ones below it:

* the language and compiler — `bndsl.parser`, `bndsl.checker`, `bndsl.ir`, `bndsl.linkplan`,
  `bndsl.rules`, `bndsl.linkgraph`, `bndsl.formatter`, `bndsl.exporters`, `bndsl.codegen`;
* execution — `bndsl.runtime` (interpreter, planner, worlds, C backend, experiments, sweeps);
* the `bnc` command line — `bndsl.cli`.

This module is the documented Python entry point above all three: it re-exports the front
end's helpers and, on first use (so that `import bndsl.parser` does not pay for numpy), the
runtime's `Agent`, `Interpreter`, `Planner`, worlds and experiment API.
"""

from __future__ import annotations

import importlib

from bndsl.diagnostics import CheckFailed, Diagnostic
from bndsl.frontend import check_file, check_source, load, loads, read_source

__version__ = "0.2.0"

_RUNTIME_EXPORTS = {
    "Agent": "bndsl.runtime.agent",
    "AgentStep": "bndsl.runtime.agent",
    "Interpreter": "bndsl.runtime.interpreter",
    "State": "bndsl.runtime.interpreter",
    "Planner": "bndsl.runtime.planner",
    "SearchTree": "bndsl.runtime.planner",
    "World": "bndsl.runtime.worlds",
    "create_world": "bndsl.runtime.worlds",
    "run_experiment": "bndsl.runtime.experiment",
}

__all__ = ["check_source", "check_file", "read_source", "load", "loads", "CheckFailed", "Diagnostic",
           *_RUNTIME_EXPORTS]


def __getattr__(name: str):
    module = _RUNTIME_EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'bndsl' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value
