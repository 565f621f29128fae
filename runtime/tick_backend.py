"""The tick backend protocol: what computes a tick, behind the one `Interpreter`.

The interpreter owns what is the same for every backend: checking and converting inputs,
states, committing a selection (the reset of the winner and θ), effects, the run loop.
A backend owns the arithmetic and the compiled code of one network:

- ``spread``: perception (sensors, goals) and the threshold loop from a `State`;
- ``spread_evaluated``: the same from given sensor truths and goal activations;
- ``evaluate``: perception alone;
- ``select``: the selection and tie rule (spec/semantics.md section 6) in the backend's
  language -- `runtime.selection.select` in Python, ``NAME_select`` in the generated C --
  which the threshold loop applies to every round and the planner to rank a node's
  children;
- ``outputs``: a behavior's `do` block on converted inputs (the planner's controllers
  call it, so a forward model drives the backend's own `do` code);
- ``restore`` and ``save``: a `State` into the backend's working state (the C backend's
  compiled state struct) and back out as a new `State`.

A spread starts by restoring the `State` it is handed and returns its outcome as a new
`Spread`, never writing the caller's `State`: the working state is scratch, so one
backend serves the real run and every node of a search tree at once.  After a spread the
working state is the tick's with nothing committed (``save`` gives what
`Interpreter.successor` gives for no behavior).

Two implementations: `runtime.python_backend.PythonBackend` (engines ``numpy`` and
``compiled``) and `runtime.c_backend.CBackend` (the network compiled to a shared library:
``general`` and ``unrolled``).  `TICK_BACKENDS` names them by the `--backend` names and
is imported lazily, so the interpreter never imports the C loader unless asked for it.
"""

from __future__ import annotations

import importlib
import math
from typing import Protocol, Sequence

import numpy as np

from bndsl import ir, rules
from bndsl.runtime.spreading import Topology
from bndsl.runtime.tick import Spread, State

TICK_BACKENDS: dict[str, str] = {
    "py": "bndsl.runtime.python_backend:PythonBackend",
    "c": "bndsl.runtime.c_backend:CBackend",
}

RULE_BACKENDS: dict[tuple[str, str], str] = {
    ("py", "ebn"): "bndsl.runtime.ebn:EbnEngine",
    ("c", "ebn"): "bndsl.runtime.c_ebn:CEbnEngine",
}
"""A backend's implementation for a rule with a tick of its own (spec/semantics.md
section 14), in place of the backend's threshold-loop one."""

Outputs = dict[str, float | bool]

ENGINES: dict[str, tuple[str, ...]] = {
    "py": ("numpy", "compiled"),
    "c": ("general", "unrolled"),
}
"""Each backend's engine variants: the numpy loop and the generated Python kernels; the C
list-walking loop and the written-out loop of small networks (mkc only)."""

ENGINE_NAMES: tuple[str, ...] = tuple(name for names in ENGINES.values() for name in names)

FLOAT_ENGINES: dict[str, tuple[str, ...]] = {
    "py": ("numpy",),
    "c": ("general", "unrolled"),
}
"""The variants that compute in float (`--real float`): numpy float32 arrays in the numpy
loop, C's float in both C loops.  The generated Python kernels compute in Python floats
(doubles), so they run double only."""


def check_engine(backend_name: str, engine: str | None, rule: str | None, real: str | None = None) -> None:
    """ValueError when ``engine`` is not a variant of backend ``backend_name`` for
    ``rule`` (the written-out C loop exists only for rules that have one; rule ebn runs on
    the variants its registry entry names), or when the backend has none for ``rule``, or
    none for precision ``real`` (`FLOAT_ENGINES`; rule ebn runs in double only)."""
    spec = rules.get(rule)
    if rules.is_ebn(rule) and not any(e in spec.engines for e in ENGINES.get(backend_name, ())):
        raise ValueError(f"backend `{backend_name}` has no engine for rule `{spec.name}`")
    if real not in (None, "double") and rules.is_ebn(rule):
        raise ValueError(f"rule `{spec.name}` runs in double only (no --real {real})")
    if engine is None:
        return
    if real not in (None, "double") and engine in ENGINES.get(backend_name, ()) \
            and engine not in FLOAT_ENGINES.get(backend_name, ()):
        raise ValueError(f"engine `{engine}` of backend `{backend_name}` computes in double only "
                         f"(with --real {real}: {', '.join(FLOAT_ENGINES.get(backend_name, ()))})")
    if engine not in ENGINES.get(backend_name, ()):
        raise ValueError(f"engine `{engine}` is not one of backend `{backend_name}` "
                         f"(expected one of {', '.join(ENGINES.get(backend_name, ()))})")
    if rules.is_ebn(rule) and engine not in spec.engines:
        raise ValueError(f"engine `{engine}` does not exist for rule `{spec.name}` "
                         f"(expected one of {', '.join(e for e in spec.engines if e in ENGINES[backend_name])})")
    if engine == "unrolled" and not spec.written_out:
        raise ValueError(f"engine `unrolled` does not exist for rule `{spec.name}`")


class TickBackend(Protocol):
    """Computes ticks of one network (see the module docstring)."""

    name: str
    """The `--backend` name: ``py`` or ``c``."""
    engine: str
    """The engine variant that runs (`ENGINES`)."""

    def evaluate(self, values: tuple, counts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Sensor truths (bool[S]) and goal activations (float[G]) for converted input
        ``values`` and proposition ``counts``."""

    def spread(self, state: State, values: tuple, counts: np.ndarray) -> Spread:
        """Perception and the threshold loop from ``state`` (not changed) on ``values``
        with ``counts`` (the tick's own)."""

    def spread_evaluated(self, state: State, truths: np.ndarray, goals: np.ndarray,
                         counts: np.ndarray, values: tuple) -> Spread:
        """The threshold loop from already evaluated sensor truths and goal activations."""

    def outputs(self, behavior: int | None, values: tuple, counts: np.ndarray,
                truths: np.ndarray | None = None) -> Outputs:
        """The outputs when ``behavior`` runs on ``values`` (None: the defaults).
        ``truths``, when given, are the sensors of ``values`` and ``counts`` already
        evaluated (a committed tick's)."""

    def select(self, candidates: Sequence[int], values: Sequence[float], theta: float = -math.inf) -> int | None:
        """The winner among ``candidates`` (behavior indices, ascending) whose ``values``
        (their activations, in the same order) exceed ``theta``, by the selection and
        tie rule; None when none does."""

    def restore(self, state: State) -> None:
        """Make ``state`` the working state (copied: ``state`` itself is never written)."""

    def save(self) -> State:
        """The working state as a new `State`: the one restored, or after a spread the
        tick's with nothing committed.  ValueError before any restore or spread."""


def open_backend(name: str, network: ir.Network, rule: str, topology: Topology,
                 engine: str | None, real: str = "double") -> TickBackend:
    """The backend called ``name`` for ``network`` under ``rule``; ``engine`` forces one of
    its variants (None: it chooses by the network's size and the precision ``real``).
    ValueError for a name or engine that does not exist or cannot compute in ``real``."""
    if name not in TICK_BACKENDS:
        raise ValueError(f"unknown backend `{name}` (expected one of {', '.join(TICK_BACKENDS)})")
    check_engine(name, engine, rule, real)
    module_name, _, attribute = RULE_BACKENDS.get((name, rules.get(rule).name), TICK_BACKENDS[name]).partition(":")
    factory = getattr(importlib.import_module(module_name), attribute)
    # a backend that runs double only (check_engine refused float for it) takes no ``real``
    return factory(network, rule, topology, engine, **({} if real == "double" else {"real": real}))

