"""Arena layouts of the Khepera world: walls, obstacles, the lamp and the recharge area.

A layout is plain data so that the world, the plots and the start-pose sampler all read the
same geometry, and so that a new arena is one entry in `LAYOUTS`.  Coordinates are
millimetres in a 1000 x 1000 arena with the origin in the lower-left corner, x to the right
and y up (Khepera Simulator 2.0's arena size; DESIGN.md section 3b).

``paper`` follows the paper's Figure 4 in spirit: a walled square with a few blocks, and the
recharge area in a corner with the light source inside it.  The exact blocks of Figure 4 are
not recoverable from the paper, so they are our choice, kept few and large enough that the
IR sensors (range 54 mm) see them before the robot touches them.
"""

from __future__ import annotations

from dataclasses import dataclass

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


def get_layout(name: str) -> Layout:
    """The layout called ``name``; `KeyError` lists the known names."""
    try:
        return LAYOUTS[name]
    except KeyError:
        raise KeyError(f"unknown layout `{name}` (known: {', '.join(sorted(LAYOUTS))})") from None
