"""runtime: executing behavior networks (interpreter, planner, worlds, C-backend loader).

`Agent` is the embedding API (`runtime.agent`); `Interpreter` and `State` the lower-level
tick API the planner and worlds use (`runtime.interpreter`).  Imported lazily so that
`import runtime.worlds` does not pay for numpy.
"""

from __future__ import annotations

__all__ = ["Agent", "AgentStep", "Interpreter", "State"]


def __getattr__(name: str):
    if name in ("Agent", "AgentStep"):
        from runtime import agent

        return getattr(agent, name)
    if name in ("Interpreter", "State"):
        from runtime import interpreter

        return getattr(interpreter, name)
    raise AttributeError(f"module 'runtime' has no attribute {name!r}")
