"""bndsl.runtime: executing behavior networks (interpreter, planner, worlds, C-backend loader).

Installed as `bndsl.runtime` from the `runtime/` folder.  `Agent` is the embedding API
(`bndsl.runtime.agent`); `Interpreter` and `State` the lower-level tick API the planner and
worlds use (`bndsl.runtime.interpreter`).  Imported lazily so that `import
bndsl.runtime.worlds` does not pay for numpy.
"""

from __future__ import annotations

__all__ = ["Agent", "AgentStep", "Interpreter", "State"]


def __getattr__(name: str):
    if name in ("Agent", "AgentStep"):
        from bndsl.runtime import agent

        return getattr(agent, name)
    if name in ("Interpreter", "State"):
        from bndsl.runtime import interpreter

        return getattr(interpreter, name)
    raise AttributeError(f"module 'bndsl.runtime' has no attribute {name!r}")
