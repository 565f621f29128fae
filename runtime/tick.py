"""What one tick reads and writes, shared by the interpreter and every tick backend.

`State` carries from one tick to the next, `Spread` is a tick's spreading before any
selection, `TickResult` a committed tick.  Plain data in a module of its own, so the
interpreter and the backends it composes (`bndsl.runtime.tick_backend`) both use them
without importing each other.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass, field

import numpy as np


@dataclass(eq=False)
class State:
    """What one tick hands to the next.

    ``activation`` float64[B] (B behaviors, declaration order), ``theta`` the current
    threshold, ``counts`` int64[S] the count of every sensor (only state propositions'
    counts are read: true while positive), ``tick`` the number of ticks committed.
    """

    activation: np.ndarray
    theta: float
    counts: np.ndarray
    tick: int = 0

    def copy(self) -> "State":
        return State(self.activation.copy(), self.theta, self.counts.copy(), self.tick)

    def key(self) -> bytes:
        """An exact, hashable summary (activation, θ and counts; not the tick number):
        equal keys mean equal futures for equal inputs (the planner's transpositions)."""
        return self.activation.tobytes() + struct.pack("<d", self.theta) + self.counts.tobytes()


@dataclass(eq=False)
class Spread:
    """The outcome of one tick's spreading and threshold loop, before any selection.

    ``theta`` is the threshold the last round was compared with (the winner beat it);
    ``theta_after`` is θ after the loop (``theta`` when there is a winner, else lowered
    once more by the last empty round).  ``activation`` is after the last round, before
    any reset.  ``winner`` is the network's own choice (None when no round had a
    candidate).  ``values`` are the converted inputs, kept so that `commit` can run the
    selected behavior's `do` block on them.
    """

    tick: int
    theta: float
    theta_after: float
    rounds: int
    activation: np.ndarray
    executable: np.ndarray
    winner: int | None
    truths: np.ndarray
    goals: np.ndarray
    counts: np.ndarray
    values: tuple = field(repr=False, default=())


@dataclass(eq=False)
class TickResult(Spread):
    """A committed tick: the `Spread` plus the behavior that ran and the outputs.

    ``selected`` is the behavior that ran (the winner, or the forced behavior);
    ``forced`` is True when it differs from the network's own ``winner``.
    """

    selected: int | None = None
    outputs: dict[str, float | bool] = field(default_factory=dict)
    forced: bool = False
