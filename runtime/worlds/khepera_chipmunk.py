"""Direct calls into Chipmunk for the Khepera world's hot path (planning rolls it a lot).

A planning decision at breadth 2 / depth 8 restores the robot ~500 times and runs ~2,000
ticks of 6 physics steps, 8 light readings and a few IR rays each.  pymunk's Python layer
around those C calls -- argument asserts, `Vec2d` and query-info objects per result, a
Python trampoline per point-query hit, bookkeeping dictionaries on every add and remove, a
wrapper object with a finalizer and a user-data handle per joint -- cost several times the
C work it wraps.  The helpers here call pymunk's own compiled Chipmunk library (`lib`)
directly.

Why the results stay bit for bit the same: every helper makes *exactly* the Chipmunk calls,
with the same arguments and in the same order, that the pymunk code it replaces makes;
only Python-side work is dropped.  The one place that calls something else is
`StaticShapes.planes`, which replaces `Space.point_query` by `cpShapePointQuery` on every
static shape that can possibly be within range -- the very function, with the very
acceptance test (``distance < max_distance``), that `cpSpacePointQuery` applies to each
candidate its spatial index returns, so the set of hits (and every number in them) is the
same.  `tests/test_khepera_world.py` checks both against pymunk's own queries.

Only the world's robot is managed here; the arena stays ordinary pymunk objects.
"""

from __future__ import annotations

import pymunk
from pymunk._chipmunk import ffi, lib

NULL = ffi.NULL


def _free_constraint(constraint) -> None:
    """Finalizer of a raw joint, as pymunk's own: leave the space first if still in one
    (whichever of joint and space is collected first, neither is left dangling)."""
    space = lib.cpConstraintGetSpace(constraint)
    if space != NULL:
        lib.cpSpaceRemoveConstraint(space, constraint)
    lib.cpConstraintFree(constraint)


def new_drive_joints(control: pymunk.Body, body: pymunk.Body, drive_force: float, turn_torque: float) -> tuple:
    """The robot's `PivotJoint` and `GearJoint` as raw Chipmunk constraints, set up with the
    calls pymunk's constructors and property setters make: a pivot at both centres with
    bias off and force ``drive_force``, a gear of phase 0, ratio 1, bias off, torque
    ``turn_torque``.  New joints carry no accumulated impulses (see `KheperaWorld`)."""
    a, b = control._body, body._body
    pivot = ffi.gc(lib.cpPivotJointNew2(a, b, (0.0, 0.0), (0.0, 0.0)), _free_constraint)
    lib.cpConstraintSetMaxBias(pivot, 0.0)
    lib.cpConstraintSetMaxForce(pivot, drive_force)
    gear = ffi.gc(lib.cpGearJointNew(a, b, 0.0, 1.0), _free_constraint)
    lib.cpConstraintSetErrorBias(gear, 0.0)
    lib.cpConstraintSetMaxBias(gear, 0.0)
    lib.cpConstraintSetMaxForce(gear, turn_torque)
    return pivot, gear


class StaticShapes:
    """The arena's static shapes, indexed by a grid of cells for the IR pre-check.

    ``planes(x, y, inside)`` answers what ``space.point_query((x, y), reach, filter)``
    followed by the world's tangent-line construction answers (see
    `KheperaWorld._obstacle_planes`), without pymunk's per-hit Python objects.  Each cell
    lists the shapes whose bounding box, grown by ``reach`` plus a millimetre of slack,
    overlaps the cell: a superset of the shapes that can be within ``reach`` of a point in
    it (a box is conservative at its corners; an extra candidate only costs one query).
    In open floor a cell lists none and nothing is queried."""

    CELL = 25.0

    def __init__(self, space: pymunk.Space, reach: float) -> None:
        # The robot is the only non-static shape; every static shape passes the sensors'
        # filter (they keep the default filter), so these are all point_query can return.
        shapes = [s for s in space.shapes if s.body.body_type == pymunk.Body.STATIC]
        self._keep = tuple(shapes)                # the pointers live as long as the shapes
        self._all = tuple(s._shape for s in shapes)
        self._reach = reach
        boxes = [s.cache_bb() for s in shapes]
        slack = reach + 1.0
        left = min(bb.left for bb in boxes) - slack
        bottom = min(bb.bottom for bb in boxes) - slack
        self._origin = (left, bottom)
        self._columns = int((max(bb.right for bb in boxes) + slack - left) // self.CELL) + 1
        self._rows = int((max(bb.top for bb in boxes) + slack - bottom) // self.CELL) + 1
        cells: list[list] = [[] for _ in range(self._columns * self._rows)]
        for shape, bb in zip(self._all, boxes):
            c0, c1 = self._column(bb.left - slack), self._column(bb.right + slack)
            r0, r1 = self._row(bb.bottom - slack), self._row(bb.top + slack)
            for row in range(r0, r1 + 1):
                for column in range(c0, c1 + 1):
                    cells[row * self._columns + column].append(shape)
        self._cells = [tuple(cell) for cell in cells]
        self._info = ffi.new("cpPointQueryInfo *")

    def _column(self, x: float) -> int:
        return min(self._columns - 1, max(0, int((x - self._origin[0]) // self.CELL)))

    def _row(self, y: float) -> int:
        return min(self._rows - 1, max(0, int((y - self._origin[1]) // self.CELL)))

    def near(self, x: float, y: float) -> tuple:
        """The shapes that can be within reach of (x, y) (all of them outside the grid)."""
        column = int((x - self._origin[0]) // self.CELL)
        row = int((y - self._origin[1]) // self.CELL)
        if 0 <= column < self._columns and 0 <= row < self._rows:
            return self._cells[row * self._columns + column]
        return self._all

    def planes(self, x: float, y: float, inside: float) -> list[tuple[float, float, float, float]] | None:
        """For each static shape closer than the reach: (nearest point, unit normal from the
        centre towards it); None when one is within ``inside``.  The hits are those of
        `cpSpacePointQuery` (the same function, the same ``distance < reach`` test), in
        grid order instead of index order, which no caller depends on."""
        candidates = self.near(x, y)
        if not candidates:
            return []
        planes = []
        info, reach, query, point = self._info, self._reach, lib.cpShapePointQuery, (x, y)
        for shape in candidates:
            distance = query(shape, point, info)
            if distance < reach:
                if distance <= inside:
                    return None
                nearest, gradient = info.point, info.gradient
                planes.append((nearest.x, nearest.y, -gradient.x, -gradient.y))
        return planes


class RayCaster:
    """`Space.segment_query_first` reduced to the one number the IR model needs: the
    fraction of the segment travelled to the first hit (`cpSpaceSegmentQueryFirst`, the
    same call with the same arguments), or None when nothing is hit."""

    def __init__(self, space: pymunk.Space, shape_filter: pymunk.ShapeFilter) -> None:
        self._space = space._space
        self._filter = shape_filter
        self._info = ffi.new("cpSegmentQueryInfo *")

    def first_alpha(self, start: tuple[float, float], end: tuple[float, float]) -> float | None:
        if lib.cpSpaceSegmentQueryFirst(self._space, start, end, 0.0, self._filter, self._info) == NULL:
            return None
        return self._info.alpha
