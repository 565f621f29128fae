"""The threshold loop of one tick, as a numpy loop or as generated straight-line code.

Within a tick the sensors, goals and therefore the active links are fixed; only the
activation vector changes from round to round.  So the loop can be specialised to one
link pattern.  Two implementations of the same rules (spec/semantics.md sections 2-6):

- `numpy_loop`: array operations over the active edges (`Topology.internal`); its cost
  grows with the number of links, not of Python statements.  Used for larger networks.
- `compile_loop`: for small networks, Python source with one statement per behavior
  and link, generated once per sensor-truth pattern (patterns repeat: the Khepera
  network sees a handful) and cached.  Why: a numpy call costs about a microsecond
  whatever the array size, a round needs six of them, and the Khepera network averages
  eight rounds per tick under random inputs -- the 50 µs budget of 20,000 ticks/s is
  gone before the inputs are read.  The generated code has no loop over behaviors; it
  is the same idea as the C backend's generated step function, in Python.

Both perform the same floating-point operations in the same order (spec/semantics.md
section 3: every sum left to right), so they agree to the last bit -- and so does the
generated C.  The tests hold them to exact equality.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from bndsl.runtime.selection import TIE_TOLERANCE, select
from bndsl.runtime.spreading import TickLinks, Topology

SMALL_NETWORK = 24
"""Networks with at most this many behaviors get generated kernels."""

LoopResult = tuple  # (activation, theta checked last, theta after the loop, rounds, winner or None)


def numpy_loop(topology: Topology, links: TickLinks, activation: np.ndarray, theta: float,
               drive: np.ndarray, cap: float, decay: float, max_rounds: int) -> LoopResult:
    """Spread until an executable behavior exceeds θ or ``max_rounds`` rounds ran."""
    executable = links.executable
    checked = theta
    for rounds in range(1, max_rounds + 1):
        activation = spread_round(topology, links, activation, drive, cap)
        candidates = activation > theta
        candidates &= executable
        if candidates.any():
            found = np.flatnonzero(candidates)
            # float64 values as Python floats (faster); float32 ones as numpy scalars, so
            # that the tie rule's arithmetic stays in float32
            values = activation[found].tolist() if activation.dtype == np.float64 else list(activation[found])
            return activation, theta, theta, rounds, select(found.tolist(), values, theta)
        checked = theta
        theta = theta * decay
    return activation, checked, theta, max_rounds, None


def spread_round(topology: Topology, links: TickLinks, activation: np.ndarray, drive: np.ndarray,
                 cap: float) -> np.ndarray:
    """One round: a' = max(0, a + (Δ1 + Δ2) + Δ3), then scaled down to a total of ``cap``
    (π·N).  ``np.maximum(x, 0.0)`` also turns -0.0 into 0.0.  In float32 (``cap`` a
    numpy float32) the total and the scale stay numpy float32 scalars."""
    raw = activation + drive
    raw += topology.internal(activation, links)
    np.maximum(raw, 0.0, out=raw)
    if raw.dtype != np.float64:
        total = np.cumsum(raw)[-1] if len(raw) else raw.dtype.type(0.0)
        if total > cap:
            raw *= cap / total
        return raw
    total = float(np.cumsum(raw)[-1]) if len(raw) else 0.0   # left to right, as the generated code and C
    if total > cap:
        raw *= cap / total
    return raw


def compile_drive(topology: Topology) -> Callable[[list, list], list]:
    """``drive(state_drive, goals) -> list``: Δ1 + Δ2 per behavior, as generated code, with
    the same additions in the same order as `Topology.goal_drive` (entry order)."""
    B = topology.n_behaviors
    permanent = set(topology.permanent_goals)

    def want(g: int) -> str:   # a permanent goal's drive is 1 (`Topology.wanted`)
        return "1.0" if g in permanent else f"g[{g}]"

    terms: list[list[str]] = [[] for _ in range(B)]
    if topology.spec.goal_loss == "wanted":
        for b, g, w in zip(topology.goal_entry_behavior.tolist(), topology.goal_entry_goal.tolist(),
                           topology.goal_entry_weight.tolist()):
            terms[b].append(f"{w!r} * {want(g)}")
        parts = [" + ".join(t) if t else "0.0" for t in terms]
    else:
        gains: list[list[str]] = [[] for _ in range(B)]
        losses: list[list[str]] = [[] for _ in range(B)]
        for b, g, w in zip(topology.added_goal_behavior.tolist(), topology.added_goal.tolist(),
                           topology.added_goal_weight.tolist()):
            gains[b].append(f"{w!r} * {want(g)}")
        for b, g, w in zip(topology.deleted_goal_behavior.tolist(), topology.deleted_goal.tolist(),
                           topology.deleted_goal_weight.tolist()):
            losses[b].append(f"{w!r} * (1.0 - g[{g}])")
        parts = [f"({' + '.join(gains[b]) or '0.0'}) - ({' + '.join(losses[b]) or '0.0'})" for b in range(B)]
    source = "def drive(s, g):\n    return [" + ", ".join(f"s[{b}] + ({parts[b]})" for b in range(B)) + "]\n"
    namespace: dict = {"__builtins__": {}}
    exec(compile(source, "<goal drive>", "exec"), namespace)
    return namespace["drive"]


def compile_loop(links: TickLinks, n_behaviors: int, cap: float) -> Callable[..., LoopResult]:
    """A function ``loop(a, d, theta, decay, max_rounds)`` (``a``, ``d`` lists) running the
    threshold loop for this link pattern; returns lists instead of arrays."""
    B = n_behaviors
    into: list[list[str]] = [[] for _ in range(B)]
    for s, t, w in zip(links.source.tolist(), links.target.tolist(), links.weight.tolist()):
        if w != 0.0:     # an inactive link adds an exact zero: leave it out
            into[t].append(f"a{s} * {w!r}")
    lines = ["a" + ", a".join(map(str, range(B))) + ", = a" if B else "pass",
             "d" + ", d".join(map(str, range(B))) + ", = d" if B else "pass",
             "checked = theta",
             "for r in range(1, max_rounds + 1):"]
    body: list[str] = []
    takes: list[list[str]] = [[] for _ in range(B)]
    for j, (c, b, w, mutual) in enumerate(zip(links.inhibitor.tolist(), links.inhibited.tolist(),
                                               links.inhibit_weight.tolist(), links.inhibit_mutual.tolist())):
        if w == 0.0:
            continue
        amount = f"min(a{c} * {w!r}, a{b})"
        weaker = f"a{c} < a{b} - {TIE_TOLERANCE!r} * a{b}"
        body.append(f"k{j} = 0.0 if {weaker} else {amount}" if mutual else f"k{j} = {amount}")
        takes[b].append(f"k{j}")
    for b in range(B):
        internal = " + ".join(into[b]) or "0.0"
        if takes[b]:
            internal = f"({internal}) - ({' + '.join(takes[b])})"
        body.append(f"n{b} = (a{b} + d{b}) + ({internal})")
        body.append(f"n{b} = n{b} if n{b} > 0.0 else 0.0")
    names = [f"n{b}" for b in range(B)]
    if B:
        body.append("t = " + " + ".join(names))
        body.append(f"if t > {cap!r}:")
        body.append(f"    f = {cap!r} / t")
        body.extend(f"    {n} *= f" for n in names)
    executable = np.flatnonzero(links.executable).tolist()
    if executable:
        exec_names = [f"n{b}" for b in executable]
        body.append("if " + " or ".join(f"{n} > theta" for n in exec_names) + ":")
        body.append(f"    return [{', '.join(names)}], theta, theta, r, "
                    f"_select({tuple(executable)!r}, ({', '.join(exec_names)},), theta)")
    if B:
        body.append(", ".join(f"a{b}" for b in range(B)) + " = " + ", ".join(names))
    body.append("checked = theta")
    body.append("theta = theta * decay")
    lines.extend("    " + line for line in body)
    lines.append(f"return [{', '.join(f'a{b}' for b in range(B))}], checked, theta, max_rounds, None")
    source = "def loop(a, d, theta, decay, max_rounds):\n" + "".join(f"    {line}\n" for line in lines)
    namespace = {"__builtins__": {"range": range, "min": min}, "_select": select}
    exec(compile(source, "<threshold loop>", "exec"), namespace)
    function = namespace["loop"]
    function.__source__ = source
    return function
