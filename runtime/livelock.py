"""Livelock: a run that keeps selecting behaviors but gets nowhere.

A robot caught between obstacles never stops -- every tick selects a behavior and the
wheels turn -- so neither "nothing executable" nor the goals end its run; without this check
it runs silently to the tick limit.  `LivelockDetector` calls a run *stuck* when, over the
last `WINDOW` ticks, two to `MAX_BEHAVIORS` different behaviors were selected (the same few
alternating) and every position the world reported lay within `RADIUS` of the centre of
their bounding box.  One behavior held in place is not a livelock by this rule: charging or
waiting looks like that and is progress the region cannot see.

The behavior part is world-independent; the region needs a world that reports where it is
(an optional ``position()`` returning (x, y), or None), so worlds without one are never
called stuck by this rule.  The thresholds are chosen for the Khepera arena: 4,000 ticks is
at least 4 m of driving at the slowest controller's speed, and a 200 mm radius is a few
robot lengths; a run that stays in such a disc that long while the same few behaviors
alternate is going round in circles, not slowly getting there.
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass
from typing import Sequence

STOP_STUCK = "stuck"
WINDOW = 4000
RADIUS = 200.0
MAX_BEHAVIORS = 3
CHECK_EVERY = 250


@dataclass(frozen=True)
class Stuck:
    """Where and how a run got stuck: the window's first and last tick, the centre and
    radius of the disc its positions stayed in, and the behaviors selected in it (name ->
    selections; ``none`` for ticks that selected nothing)."""

    since_tick: int
    tick: int
    centre: tuple[float, float]
    radius: float
    behaviors: dict[str, int]

    def as_json(self) -> dict:
        return {"since_tick": self.since_tick, "tick": self.tick, "centre": [self.centre[0], self.centre[1]],
                "radius_mm": self.radius, "behaviors": dict(self.behaviors)}

    def describe(self) -> str:
        return describe(self.as_json())


def describe(stuck: dict) -> str:
    """One line from a `Stuck.as_json` document (as results files hold it)."""
    behaviors = ", ".join(f"{name} {count}" for name, count in stuck["behaviors"].items())
    x, y = stuck["centre"]
    return (f"stuck since tick {stuck['since_tick']} within {stuck['radius_mm']:.0f} mm of ({x:.0f}, {y:.0f}), "
            f"selecting {behaviors}")


class LivelockDetector:
    """Watches one run tick by tick (`update`) and says when it is stuck."""

    def __init__(self, names: Sequence[str], *, window: int = WINDOW, radius: float = RADIUS,
                 max_behaviors: int = MAX_BEHAVIORS, check_every: int = CHECK_EVERY) -> None:
        self.names = list(names)
        self.window, self.radius, self.max_behaviors, self.check_every = window, radius, max_behaviors, check_every
        self._x: list[float] = []
        self._y: list[float] = []
        self._selected: list[int | None] = []
        self._ticks = 0

    def update(self, selected: int | None, position: tuple[float, float] | None) -> Stuck | None:
        """Record one tick (the behavior it selected, the world's position after it);
        a `Stuck` when the run has been stuck for the whole window, else None."""
        if position is None:
            return None
        self._ticks = ticks = self._ticks + 1
        xs = self._x
        xs.append(position[0])
        self._y.append(position[1])
        self._selected.append(selected)
        if ticks < self.window or ticks % self.check_every:
            return None
        if len(xs) > 2 * self.window:                 # keep the lists short
            del xs[:-self.window], self._y[:-self.window], self._selected[:-self.window]
        chosen = Counter(self._selected[-self.window:])
        if not 2 <= len(chosen) <= self.max_behaviors:
            return None
        xs, ys = self._x[-self.window:], self._y[-self.window:]
        x0, x1, y0, y1 = float(min(xs)), float(max(xs)), float(min(ys)), float(max(ys))
        half_diagonal = 0.5 * math.hypot(x1 - x0, y1 - y0)
        if half_diagonal > self.radius:
            return None
        behaviors = {("none" if b is None else self.names[b]): n for b, n in chosen.most_common()}
        return Stuck(self._ticks - self.window, self._ticks, (0.5 * (x0 + x1), 0.5 * (y0 + y1)),
                     half_diagonal, behaviors)
