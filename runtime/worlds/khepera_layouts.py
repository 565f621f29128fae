"""Arena layouts of the Khepera world: walls, obstacles, the lamp and the recharge area.

A layout is plain data so that the world, the plots and the start-pose sampler all read the
same geometry, and so that a new arena is one entry in `LAYOUTS`.  Coordinates are
millimetres in a 1000 x 1000 arena with the origin in the lower-left corner, x to the right
and y up (Khepera Simulator 2.0's arena size).

``paper`` follows the paper's Figure 4 in spirit: a walled square with a few blocks, and the
recharge area in a corner with the light source inside it.  The exact blocks of Figure 4 are
not recoverable from the paper, so they are our choice, kept few and large enough that the
IR sensors (range 54 mm) see them before the robot touches them.

``random:SEED`` (`random_layout`) is the same arena, lamp and recharge corner with a seeded
set of boxes and pillars covering about ``density`` of the floor.  Obstacles are drawn one
after the other and kept only where they leave a passage of at least `MIN_GAP` to every
other obstacle, to the walls and to the recharge area.  Why a minimum gap and not just "the
robot fits": the robot is 55 mm wide, but its controllers treat anything within ~30 mm as an
obstacle and turn away from it, so a slot of 60-100 mm is one the disc fits through and the
controller cannot drive; two robot widths (110 mm) leave a passage it can.  The number of
obstacles follows from the density (they are drawn until their area reaches it); when no
free place is found after `ATTEMPTS` draws the layout keeps what it has (its description
states the density reached).  Reachability of the recharge area from the start poses is
checked, for every layout, on a grid (`khepera_reach`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

ARENA_SIZE = 1000.0
WALL_THICKNESS = 40.0


@dataclass(frozen=True)
class Box:
    """An axis-aligned block from (x0, y0) to (x1, y1)."""

    x0: float
    y0: float
    x1: float
    y1: float

    def vertices(self) -> tuple[tuple[float, float], ...]:
        return ((self.x0, self.y0), (self.x1, self.y0), (self.x1, self.y1), (self.x0, self.y1))


@dataclass(frozen=True)
class Disc:
    """A round obstacle (a pillar) of ``radius`` around (x, y)."""

    x: float
    y: float
    radius: float


@dataclass(frozen=True)
class Layout:
    """One arena.  ``area`` is the recharge area (x0, y0, x1, y1); the robot is *in* it when
    its centre is.  ``light`` is the lamp position; it should lie inside ``area`` (the
    paper's setting) so that following the light leads into the area."""

    name: str
    description: str
    obstacles: tuple[Box | Disc, ...]
    light: tuple[float, float]
    area: tuple[float, float, float, float]
    size: float = ARENA_SIZE

    def in_area(self, x: float, y: float) -> bool:
        x0, y0, x1, y1 = self.area
        return x0 <= x <= x1 and y0 <= y <= y1

    def walls(self) -> tuple[Box, ...]:
        """Four blocks just outside the arena, so the inner wall faces are exactly at 0 and
        ``size`` (thick blocks rather than thin segments: nothing can tunnel through)."""
        s, t = self.size, WALL_THICKNESS
        return (
            Box(-t, -t, s + t, 0.0),
            Box(-t, s, s + t, s + t),
            Box(-t, 0.0, 0.0, s),
            Box(s, 0.0, s + t, s),
        )


CORNER_AREA = (750.0, 750.0, 1000.0, 1000.0)
CORNER_LIGHT = (875.0, 875.0)

LAYOUTS: dict[str, Layout] = {
    layout.name: layout
    for layout in (
        Layout(
            name="paper",
            description="Figure 4 style: five blocks and a pillar, recharge area and lamp in the upper-right corner",
            obstacles=(
                Box(180.0, 620.0, 330.0, 700.0),
                Box(430.0, 380.0, 520.0, 560.0),
                Box(650.0, 150.0, 800.0, 230.0),
                Box(150.0, 170.0, 230.0, 330.0),
                Box(600.0, 560.0, 660.0, 700.0),
                Disc(780.0, 430.0, 45.0),
            ),
            light=CORNER_LIGHT,
            area=CORNER_AREA,
        ),
        Layout(
            name="empty",
            description="walls only, recharge area and lamp in the upper-right corner",
            obstacles=(),
            light=CORNER_LIGHT,
            area=CORNER_AREA,
        ),
        Layout(
            name="cluttered",
            description="nine pillars and two blocks between the lower-left and the recharge corner",
            obstacles=(
                Disc(250.0, 250.0, 40.0),
                Disc(500.0, 250.0, 40.0),
                Disc(750.0, 250.0, 40.0),
                Disc(250.0, 500.0, 40.0),
                Disc(500.0, 500.0, 40.0),
                Disc(250.0, 750.0, 40.0),
                Disc(520.0, 780.0, 30.0),
                Disc(780.0, 520.0, 30.0),
                Disc(650.0, 650.0, 30.0),
                Box(80.0, 380.0, 160.0, 620.0),
                Box(380.0, 80.0, 620.0, 160.0),
            ),
            light=CORNER_LIGHT,
            area=CORNER_AREA,
        ),
    )
}


# --- random layouts -------------------------------------------------------------------------

PREFIX = "random:"
DEFAULT_DENSITY = 0.10
MAX_DENSITY = 0.30
MIN_GAP = 110.0
BOX_SIDES = (80.0, 300.0)
PILLAR_RADII = (30.0, 80.0)
ATTEMPTS = 2000


def is_random(name: str) -> bool:
    return name.startswith(PREFIX)


def parse_seed(name: str) -> int:
    """The SEED of ``random:SEED`` (`ValueError` unless a non-negative integer)."""
    text = name[len(PREFIX):]
    if not text.isdigit():
        raise ValueError(f"a random layout is `random:SEED` with SEED a non-negative integer, not `{name}`")
    return int(text)


def parse_density(text: str) -> float:
    """A density option: a number in (0, `MAX_DENSITY`]."""
    try:
        density = float(text)
    except ValueError:
        raise ValueError(f"density must be a number, not `{text}`") from None
    if not 0.0 < density <= MAX_DENSITY:
        raise ValueError(f"density must be within (0, {MAX_DENSITY:g}], not `{text}`")
    return density


def _box_box(a: Box, b: Box) -> float:
    dx = max(b.x0 - a.x1, a.x0 - b.x1, 0.0)
    dy = max(b.y0 - a.y1, a.y0 - b.y1, 0.0)
    return math.hypot(dx, dy)


def _box_point(box: Box, x: float, y: float) -> float:
    return math.hypot(max(box.x0 - x, x - box.x1, 0.0), max(box.y0 - y, y - box.y1, 0.0))


def gap(a: Box | Disc, b: Box | Disc) -> float:
    """The width of the free passage between two obstacles (0 when they overlap)."""
    if isinstance(a, Box) and isinstance(b, Box):
        return _box_box(a, b)
    if isinstance(a, Disc) and isinstance(b, Disc):
        return max(0.0, math.hypot(a.x - b.x, a.y - b.y) - a.radius - b.radius)
    box, disc = (a, b) if isinstance(a, Box) else (b, a)
    return max(0.0, _box_point(box, disc.x, disc.y) - disc.radius)


def _bounds(item: Box | Disc) -> tuple[float, float, float, float]:
    if isinstance(item, Box):
        return item.x0, item.y0, item.x1, item.y1
    return item.x - item.radius, item.y - item.radius, item.x + item.radius, item.y + item.radius


def _area(item: Box | Disc) -> float:
    if isinstance(item, Box):
        return (item.x1 - item.x0) * (item.y1 - item.y0)
    return math.pi * item.radius * item.radius


def _against_walls(item: Box | Disc, size: float) -> Box | Disc:
    """``item`` moved against each wall it is closer to than `MIN_GAP`: a slot between an
    obstacle and a wall is either a passage or none at all."""
    x0, y0, x1, y1 = _bounds(item)
    dx = -x0 if x0 < MIN_GAP else size - x1 if size - x1 < MIN_GAP else 0.0
    dy = -y0 if y0 < MIN_GAP else size - y1 if size - y1 < MIN_GAP else 0.0
    if isinstance(item, Box):
        return Box(item.x0 + dx, item.y0 + dy, item.x1 + dx, item.y1 + dy)
    return Disc(item.x + dx, item.y + dy, item.radius)


def random_layout(seed: int, density: float = DEFAULT_DENSITY) -> Layout:
    """The layout ``random:SEED`` at ``density`` (see the module docstring); the same
    (seed, density) always gives the same layout."""
    rng = np.random.default_rng((int(seed), 0x1A70))
    size = ARENA_SIZE
    area = Box(*CORNER_AREA)
    target = density * size * size
    placed: list[Box | Disc] = []
    covered = 0.0
    while covered < target:
        for _ in range(ATTEMPTS):
            kind, u, v, w, z = rng.uniform(0.0, 1.0, 5).tolist()
            if kind < 0.5:
                width = BOX_SIDES[0] + (BOX_SIDES[1] - BOX_SIDES[0]) * w
                height = BOX_SIDES[0] + (BOX_SIDES[1] - BOX_SIDES[0]) * z
                x0, y0 = u * (size - width), v * (size - height)
                item: Box | Disc = Box(round(x0, 1), round(y0, 1), round(x0 + width, 1), round(y0 + height, 1))
            else:
                radius = round(PILLAR_RADII[0] + (PILLAR_RADII[1] - PILLAR_RADII[0]) * w, 1)
                item = Disc(round(radius + u * (size - 2 * radius), 1), round(radius + v * (size - 2 * radius), 1), radius)
            item = _against_walls(item, size)
            if gap(item, area) < MIN_GAP or any(gap(item, other) < MIN_GAP for other in placed):
                continue
            break
        else:
            break
        placed.append(item)
        covered += _area(item)
    reached = covered / (size * size)
    return Layout(
        name=f"{PREFIX}{int(seed)}",
        description=(f"{len(placed)} seeded boxes and pillars covering {reached:.3f} of the floor "
                     f"(density asked {density:g}), recharge area and lamp in the upper-right corner"),
        obstacles=tuple(placed),
        light=CORNER_LIGHT,
        area=CORNER_AREA,
    )


def get_layout(name: str, density: float | None = None) -> Layout:
    """The layout called ``name`` (a named one, or ``random:SEED`` at ``density``, default
    `DEFAULT_DENSITY`); `KeyError` lists the known names, `ValueError` a malformed seed."""
    if is_random(name):
        return random_layout(parse_seed(name), DEFAULT_DENSITY if density is None else density)
    try:
        return LAYOUTS[name]
    except KeyError:
        raise KeyError(f"unknown layout `{name}` (known: {', '.join(sorted(LAYOUTS))}, random:SEED)") from None
