"""The selection and tie rule (spec/semantics.md section 6), written once for Python.

Every Python engine (the numpy loop, the generated kernels) picks a round's winner with
`select`, and the planner ranks a node's children with `rank`, which is a backend's
``select`` applied again and again; the generated C has the one C twin, ``NAME_select`` in
`bndsl/codegen/templates/select.c.j2`, the C tick backend's ``select``.  Written over plain sequences, because a round has
few candidates and a numpy call costs more than comparing a handful of floats.
"""

from __future__ import annotations

import math
from typing import Callable, Sequence

TIE_TOLERANCE = 1e-9
"""Relative tolerance of every equality the rules test: two candidates whose activations
differ by at most this fraction of the largest are tied (the earlier-declared one wins),
and maes89's "the weaker of two mutual conflictors does not inhibit" uses it too -- so
that symmetric behaviors stay symmetric whatever order a backend adds in."""


def select(candidates: Sequence[int], values: Sequence[float], theta: float = -math.inf) -> int | None:
    """The winner among ``candidates`` (behavior indices, ascending) whose ``values``
    (their activations, in the same order) exceed ``theta``: with m the largest such
    value, the first of them with a value >= m - 1e-9 m; None when none exceeds ``theta``.

    Activations are never negative (a round clips them at 0), so m - 1e-9 m is m less
    1e-9 of its size; a nan never exceeds anything and is never a candidate.
    """
    above = [value for value in values if value > theta]
    if not above:
        return None
    best = max(above)
    floor = best - TIE_TOLERANCE * best
    for index, value in zip(candidates, values):
        if value > theta and value >= floor:
            return index
    return None


def rank(candidates: Sequence[int], values: Sequence[float], limit: int,
         chooser: Callable[[Sequence[int], Sequence[float]], int | None] = select) -> list[int]:
    """Up to ``limit`` of ``candidates``, best first: `select` (no threshold) again and
    again over those not yet ranked, so the first is the network's own winner whenever
    it has one and ties break exactly as in a tick.  ``chooser`` is the `select` of the
    backend whose ticks are ranked (a tick backend's ``select``: C's for the C backend)."""
    remaining, left = list(candidates), list(values)
    ranked: list[int] = []
    while remaining and len(ranked) < limit:
        winner = chooser(remaining, left)
        if winner is None:
            break
        at = remaining.index(winner)
        del remaining[at], left[at]
        ranked.append(winner)
    return ranked
