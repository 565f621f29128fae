"""Can the robot's disc get from a start pose to the recharge area?  A grid answer.

The configuration space of a disc is the floor shrunk by its radius: the disc fits where its
centre is at least its radius from every wall and obstacle.  `ReachabilityGrid` samples
that space on square cells of `CELL` mm (a cell is free when its centre is), then floods the
free cells from those whose centre lies in the recharge area, four neighbours at a time.  A
start pose is reachable when its cell was flooded.

Why a grid and not exact geometry: the layouts mix boxes and discs, and the question is one
of connectivity, which a 5 mm grid answers conservatively enough here -- a passage the disc
passes with less than a cell to spare may be missed (then a start behind it is redrawn,
never accepted wrongly), and every passage of a random layout is at least
`khepera_layouts.MIN_GAP` wide, twenty cells more than the disc.
"""

from __future__ import annotations

from collections import deque

import numpy as np

from bndsl.runtime.worlds.khepera_layouts import Box, Disc, Layout

CELL = 5.0


class ReachabilityGrid:
    """Which cells of ``layout`` the robot's centre can reach from the recharge area."""

    def __init__(self, layout: Layout, radius: float, cell: float = CELL) -> None:
        self.layout, self.cell = layout, cell
        n = int(round(layout.size / cell))
        centres = (np.arange(n) + 0.5) * cell
        x, y = np.meshgrid(centres, centres, indexing="ij")
        free = (x >= radius) & (x <= layout.size - radius) & (y >= radius) & (y <= layout.size - radius)
        for item in layout.obstacles:
            if isinstance(item, Box):
                dx = np.maximum(np.maximum(item.x0 - x, x - item.x1), 0.0)
                dy = np.maximum(np.maximum(item.y0 - y, y - item.y1), 0.0)
                free &= np.hypot(dx, dy) >= radius
            elif isinstance(item, Disc):
                free &= np.hypot(x - item.x, y - item.y) >= item.radius + radius
        self.free = free
        x0, y0, x1, y1 = layout.area
        seeds = free & (x >= x0) & (x <= x1) & (y >= y0) & (y <= y1)
        self.reached = _flood(free, seeds)

    def _index(self, x: float, y: float) -> tuple[int, int] | None:
        i, j = int(x // self.cell), int(y // self.cell)
        n = self.free.shape[0]
        return (i, j) if 0 <= i < n and 0 <= j < n else None

    def reachable(self, x: float, y: float) -> bool:
        """True when the cell of (x, y) is free and connected to the recharge area."""
        index = self._index(x, y)
        return index is not None and bool(self.reached[index])

    def reachable_fraction(self) -> float:
        """The share of free cells connected to the recharge area."""
        free = int(self.free.sum())
        return float(self.reached.sum()) / free if free else 0.0


def _flood(free: np.ndarray, seeds: np.ndarray) -> np.ndarray:
    """The free cells 4-connected to a seed cell (breadth-first)."""
    reached = seeds.copy()
    queue = deque(zip(*np.nonzero(seeds)))
    n, m = free.shape
    while queue:
        i, j = queue.popleft()
        for a, b in ((i + 1, j), (i - 1, j), (i, j + 1), (i, j - 1)):
            if 0 <= a < n and 0 <= b < m and free[a, b] and not reached[a, b]:
                reached[a, b] = True
                queue.append((a, b))
    return reached
