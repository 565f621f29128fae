"""The Khepera robot's physics behind one door: pymunk's public API, or its compiled module.

`KheperaWorld` moves the robot, steps the space and casts its sensors only through a
*physics* object with the methods of `PlainPymunk`.  Two implementations give the same
numbers to the bit:

* `PlainPymunk` uses pymunk's public API only (``space.remove``/``add``, body properties,
  ``PivotJoint``/``GearJoint``, ``Shape.point_query``, ``Space.segment_query_first``,
  ``Space.step``);
* `DirectChipmunk` calls pymunk's compiled Chipmunk library (``pymunk._chipmunk.lib``)
  itself: the same C functions with the same arguments in the same order as the pymunk
  code of `PlainPymunk`, without pymunk's Python layer around them -- argument asserts,
  `Vec2d` and query-info objects per result, bookkeeping dictionaries on every add and
  remove, a wrapper with a finalizer and a user-data handle per joint.  A planning decision
  at breadth 2 / depth 8 restores the robot ~500 times and runs ~2,000 ticks, and that
  layer cost several times the C work it wraps.

`open_physics` picks `DirectChipmunk` when the private module is there and is the one it was
written against (`direct_unavailable` says why not otherwise), else `PlainPymunk`; so a
pymunk whose private module moved or changed still runs, only slower.
`tests/test_khepera_physics.py` holds the two to the same readings and motions.

The IR pre-check asks which static shapes are within reach of the robot's centre.  Both
implementations take the candidates from `ShapeGrid` (plain Python: cells listing the
shapes whose grown bounding box overlaps them) and run Chipmunk's shape point query on each
with the acceptance test ``distance < reach`` that `cpSpacePointQuery` applies to the
candidates of its own index, so the hits are exactly `Space.point_query`'s.
"""

from __future__ import annotations

from typing import Callable

import pymunk

Plane = tuple[float, float, float, float]
DIRECT_FOR_MAJOR = "7"
"""The pymunk major version whose wrappers `DirectChipmunk` reproduces call for call."""


class ShapeGrid:
    """The arena's static shapes, indexed by square cells for the IR pre-check.

    Each cell lists the shapes whose bounding box, grown by ``reach`` plus a millimetre of
    slack, overlaps the cell: a superset of the shapes that can be within ``reach`` of a
    point in it (a box is conservative at its corners; an extra candidate only costs one
    query).  In open floor a cell lists none and nothing is queried."""

    CELL = 25.0

    def __init__(self, space: pymunk.Space, reach: float) -> None:
        # The robot is the only non-static shape; every static shape passes the sensors'
        # filter (they keep the default filter), so these are all point_query can return.
        shapes = tuple(s for s in space.shapes if s.body.body_type == pymunk.Body.STATIC)
        self.shapes = shapes
        self.reach = reach
        boxes = [s.cache_bb() for s in shapes]
        slack = reach + 1.0
        left = min(bb.left for bb in boxes) - slack
        bottom = min(bb.bottom for bb in boxes) - slack
        self._origin = (left, bottom)
        self._columns = int((max(bb.right for bb in boxes) + slack - left) // self.CELL) + 1
        self._rows = int((max(bb.top for bb in boxes) + slack - bottom) // self.CELL) + 1
        cells: list[list[int]] = [[] for _ in range(self._columns * self._rows)]
        for index, bb in enumerate(boxes):
            c0, c1 = self._column(bb.left - slack), self._column(bb.right + slack)
            r0, r1 = self._row(bb.bottom - slack), self._row(bb.top + slack)
            for row in range(r0, r1 + 1):
                for column in range(c0, c1 + 1):
                    cells[row * self._columns + column].append(index)
        self.cells = [tuple(cell) for cell in cells]
        self.everything = tuple(range(len(shapes)))

    def _column(self, x: float) -> int:
        return min(self._columns - 1, max(0, int((x - self._origin[0]) // self.CELL)))

    def _row(self, y: float) -> int:
        return min(self._rows - 1, max(0, int((y - self._origin[1]) // self.CELL)))

    def near(self, x: float, y: float) -> tuple[int, ...]:
        """Indices (into `shapes`) of the shapes that can be within reach of (x, y); all of
        them outside the grid."""
        return self.lookup(self.cells, self.everything)(x, y)

    def lookup(self, cells: list[tuple], everything: tuple) -> Callable[[float, float], tuple]:
        """A function (x, y) -> the entry of ``cells`` (one per cell, in `cells` order) for
        that point, ``everything`` outside the grid: the grid's arithmetic in one closure,
        for callers that keep their own per-cell tuples."""
        left, bottom = self._origin
        columns, rows, size = self._columns, self._rows, self.CELL

        def near(x: float, y: float) -> tuple:
            column = int((x - left) // size)
            row = int((y - bottom) // size)
            if 0 <= column < columns and 0 <= row < rows:
                return cells[row * columns + column]
            return everything

        return near


class PlainPymunk:
    """The robot's physics through pymunk's public API (the reference implementation).

    ``space`` holds the arena, ``control`` the kinematic body that carries the commanded
    velocity, ``body`` and ``shape`` the robot (``body`` already in the space, ``shape`` not
    yet: the first `place` adds it).  The joints pull the robot after the control body:
    a `PivotJoint` at both centres with bias off and force ``drive_force``, a `GearJoint` of
    phase 0, ratio 1, bias off and torque ``turn_torque``."""

    name = "pymunk"

    def __init__(self, space: pymunk.Space, control: pymunk.Body, body: pymunk.Body, shape: pymunk.Shape,
                 grid: ShapeGrid, sense_filter: pymunk.ShapeFilter, drive_force: float, turn_torque: float) -> None:
        self.space, self.control, self.body, self.shape = space, control, body, shape
        self.grid, self.sense_filter = grid, sense_filter
        self.drive_force, self.turn_torque = drive_force, turn_torque
        self.joints: tuple | None = None

    def _new_joints(self) -> tuple:
        pivot = pymunk.PivotJoint(self.control, self.body, (0.0, 0.0), (0.0, 0.0))
        pivot.max_bias = 0.0
        pivot.max_force = self.drive_force
        gear = pymunk.GearJoint(self.control, self.body, 0.0, 1.0)
        gear.error_bias = 0.0
        gear.max_bias = 0.0
        gear.max_force = self.turn_torque
        return pivot, gear

    def place(self, x: float, y: float, angle: float, vx: float, vy: float, w: float) -> None:
        """Put the robot in this motion state with none of Chipmunk's hidden solver state
        left over: the shape leaves the space and comes back (its cached contacts go), the
        joints are new (no accumulated impulses), and a zero-length position update applies
        and clears the body's pending position correction without moving it."""
        space, body, control = self.space, self.body, self.control
        first = self.joints is None
        if not first:
            space.remove(self.shape, *self.joints)
        body.position = (x, y)
        body.angle = angle
        body.velocity = (vx, vy)
        body.angular_velocity = w
        pymunk.Body.update_position(body, 0.0)
        control.position = (x, y)
        control.angle = angle
        self.joints = self._new_joints()
        space.add(self.shape, *self.joints)

    def pose(self) -> tuple[float, float, float]:
        """The robot's centre and heading (radians, unwrapped)."""
        x, y = self.body.position
        return x, y, self.body.angle

    def velocity(self) -> tuple[float, float, float]:
        """The robot's vx, vy and angular velocity."""
        body = self.body
        vx, vy = body.velocity
        return vx, vy, body.angular_velocity

    def advance(self, vx: float, vy: float, w: float, dt: float, steps: int) -> tuple[float, float, float]:
        """One tick: the control body driven at velocity (vx, vy) and angular velocity
        ``w`` through ``steps`` steps of ``dt``; the robot's `pose` after them (a tick's
        one read of it: the world keeps it until the robot moves again)."""
        self.control.velocity = (vx, vy)
        self.control.angular_velocity = w
        for _ in range(steps):
            self.space.step(dt)
        return self.pose()

    def planes(self, x: float, y: float, inside: float) -> list[Plane] | None:
        """For each static shape closer than the grid's reach to (x, y): its nearest point
        and the unit normal from (x, y) towards it; None when one is within ``inside``."""
        candidates = self.grid.near(x, y)
        if not candidates:
            return []
        planes, reach, shapes = [], self.grid.reach, self.grid.shapes
        for index in candidates:
            hit = shapes[index].point_query((x, y))
            if hit.distance < reach:
                if hit.distance <= inside:
                    return None
                planes.append((hit.point.x, hit.point.y, -hit.gradient.x, -hit.gradient.y))
        return planes

    def first_alpha(self, start: tuple[float, float], end: tuple[float, float]) -> float | None:
        """The fraction of the segment travelled to the first hit, None when nothing is hit."""
        hit = self.space.segment_query_first(start, end, 0.0, self.sense_filter)
        return None if hit is None else hit.alpha


class DirectChipmunk(PlainPymunk):
    """`PlainPymunk`'s operations as direct calls into pymunk's compiled Chipmunk library:
    the C calls that the pymunk code of the same method makes, in the same order.  The
    joints are raw Chipmunk constraints, freed by a finalizer that first takes them out of
    their space (as pymunk's own finalizer does); pymunk never learns of them."""

    name = "chipmunk"
    FUNCTIONS = (
        "cpBodyGetAngle", "cpBodyGetAngularVelocity", "cpBodyGetPosition", "cpBodyGetVelocity",
        "cpBodySetAngle", "cpBodySetAngularVelocity", "cpBodySetPosition", "cpBodySetVelocity",
        "cpBodyUpdatePosition", "cpConstraintFree", "cpConstraintGetSpace", "cpConstraintSetErrorBias",
        "cpConstraintSetMaxBias", "cpConstraintSetMaxForce", "cpGearJointNew", "cpPivotJointNew2",
        "cpShapePointQuery", "cpSpaceAddConstraint", "cpSpaceAddShape", "cpSpacePointQuery",
        "cpSpaceRemoveConstraint", "cpSpaceRemoveShape", "cpSpaceSegmentQueryFirst", "cpSpaceStep",
    )

    @staticmethod
    def connect() -> tuple | str:
        """(ffi, lib) of pymunk's compiled Chipmunk, or the reason it cannot serve."""
        if not pymunk.version.startswith(DIRECT_FOR_MAJOR + "."):
            return f"pymunk {pymunk.version} is not the {DIRECT_FOR_MAJOR}.x its direct calls reproduce"
        try:
            from pymunk._chipmunk import ffi, lib
        except ImportError as exc:
            return f"pymunk._chipmunk cannot be imported ({exc})"
        missing = [name for name in DirectChipmunk.FUNCTIONS if not hasattr(lib, name)]
        if missing:
            return f"pymunk._chipmunk lacks {', '.join(missing)}"
        try:
            ffi.new("cpPointQueryInfo *")
            ffi.new("cpSegmentQueryInfo *")
        except Exception as exc:  # noqa: BLE001 - cffi raises its own error types
            return f"pymunk._chipmunk's types differ ({exc})"
        probe = pymunk.Space()
        if not all(hasattr(thing, handle) for thing, handle in
                   ((probe, "_space"), (probe.static_body, "_body"), (pymunk.Circle(probe.static_body, 1.0), "_shape"))):
            return "pymunk's objects no longer expose their Chipmunk handles"
        return ffi, lib

    def __init__(self, *args, ffi, lib) -> None:
        super().__init__(*args)
        self._ffi, self._lib = ffi, lib
        self._null = ffi.NULL
        self._space, self._control, self._body = self.space._space, self.control._body, self.body._body
        self._shape = self.shape._shape
        raw = tuple(s._shape for s in self.grid.shapes)
        self._near = self.grid.lookup([tuple(raw[i] for i in cell) for cell in self.grid.cells], raw)
        self._point = ffi.new("cpPointQueryInfo *")
        self._segment = ffi.new("cpSegmentQueryInfo *")
        self._free = self._finalizer()
        # the calls of every tick, looked up once
        self._get_position, self._get_angle = lib.cpBodyGetPosition, lib.cpBodyGetAngle
        self._set_velocity, self._set_angular_velocity = lib.cpBodySetVelocity, lib.cpBodySetAngularVelocity
        self._step, self._segment_first = lib.cpSpaceStep, lib.cpSpaceSegmentQueryFirst

    def _finalizer(self) -> Callable:
        lib, null = self._lib, self._null

        def free(constraint) -> None:
            space = lib.cpConstraintGetSpace(constraint)
            if space != null:
                lib.cpSpaceRemoveConstraint(space, constraint)
            lib.cpConstraintFree(constraint)

        return free

    def _new_joints(self) -> tuple:
        ffi, lib = self._ffi, self._lib
        a, b = self._control, self._body
        pivot = ffi.gc(lib.cpPivotJointNew2(a, b, (0.0, 0.0), (0.0, 0.0)), self._free)
        lib.cpConstraintSetMaxBias(pivot, 0.0)
        lib.cpConstraintSetMaxForce(pivot, self.drive_force)
        gear = ffi.gc(lib.cpGearJointNew(a, b, 0.0, 1.0), self._free)
        lib.cpConstraintSetErrorBias(gear, 0.0)
        lib.cpConstraintSetMaxBias(gear, 0.0)
        lib.cpConstraintSetMaxForce(gear, self.turn_torque)
        return pivot, gear

    def place(self, x: float, y: float, angle: float, vx: float, vy: float, w: float) -> None:
        lib, space, body, control = self._lib, self._space, self._body, self._control
        first = self.joints is None
        if not first:
            pivot, gear = self.joints
            lib.cpSpaceRemoveShape(space, self._shape)
            lib.cpSpaceRemoveConstraint(space, pivot)
            lib.cpSpaceRemoveConstraint(space, gear)
        lib.cpBodySetPosition(body, (x, y))
        lib.cpBodySetAngle(body, angle)
        lib.cpBodySetVelocity(body, (vx, vy))
        lib.cpBodySetAngularVelocity(body, w)
        lib.cpBodyUpdatePosition(body, 0.0)
        lib.cpBodySetPosition(control, (x, y))
        lib.cpBodySetAngle(control, angle)
        pivot, gear = self.joints = self._new_joints()
        if first:
            self.space.add(self.shape)          # pymunk registers the shape once
        else:
            lib.cpSpaceAddShape(space, self._shape)
        lib.cpSpaceAddConstraint(space, pivot)
        lib.cpSpaceAddConstraint(space, gear)

    def pose(self) -> tuple[float, float, float]:
        body = self._body
        position = self._get_position(body)
        return position.x, position.y, self._get_angle(body)

    def velocity(self) -> tuple[float, float, float]:
        lib, body = self._lib, self._body
        velocity = lib.cpBodyGetVelocity(body)
        return velocity.x, velocity.y, lib.cpBodyGetAngularVelocity(body)

    def advance(self, vx: float, vy: float, w: float, dt: float, steps: int) -> tuple[float, float, float]:
        control, step, space, body = self._control, self._step, self._space, self._body
        self._set_velocity(control, (vx, vy))
        self._set_angular_velocity(control, w)
        for _ in range(steps):
            step(space, dt)              # what `Space.step` calls (no callbacks here)
        position = self._get_position(body)
        return position.x, position.y, self._get_angle(body)

    def planes(self, x: float, y: float, inside: float) -> list[Plane] | None:
        candidates = self._near(x, y)
        if not candidates:
            return []
        planes = []
        info, reach, query, point = self._point, self.grid.reach, self._lib.cpShapePointQuery, (x, y)
        for shape in candidates:
            distance = query(shape, point, info)
            if distance < reach:
                if distance <= inside:
                    return None
                nearest, gradient = info.point, info.gradient
                planes.append((nearest.x, nearest.y, -gradient.x, -gradient.y))
        return planes

    def first_alpha(self, start: tuple[float, float], end: tuple[float, float]) -> float | None:
        if self._segment_first(self._space, start, end, 0.0, self.sense_filter, self._segment) == self._null:
            return None
        return self._segment.alpha


_PRIVATE = DirectChipmunk.connect()
direct_unavailable: str | None = _PRIVATE if isinstance(_PRIVATE, str) else None
"""Why `open_physics` falls back to `PlainPymunk` (None: the direct calls are in use)."""
PHYSICS = ("auto", "chipmunk", "pymunk")


def open_physics(kind: str, *args) -> PlainPymunk:
    """The robot's physics (arguments as `PlainPymunk`'s): ``auto`` is `DirectChipmunk`
    unless `direct_unavailable`, ``chipmunk`` insists on it (`RuntimeError` if unavailable),
    ``pymunk`` is `PlainPymunk`."""
    if kind not in PHYSICS:
        raise ValueError(f"physics must be one of {', '.join(PHYSICS)}, not `{kind}`")
    if kind == "pymunk" or (kind == "auto" and direct_unavailable is not None):
        return PlainPymunk(*args)
    if direct_unavailable is not None:
        raise RuntimeError(f"direct Chipmunk calls unavailable: {direct_unavailable}")
    ffi, lib = _PRIVATE
    return DirectChipmunk(*args, ffi=ffi, lib=lib)
