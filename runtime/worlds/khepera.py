"""The simulated Khepera world: a pymunk arena, the robot, its sensors and its battery.

The world is the host of `examples/khepera.bn`: `observe()` returns exactly the inputs the
program declares (``ir[8]``, ``light[8]``, ``battery``, ``light_dist``, ``in_area``) and
`act()` consumes its outputs (``left``, ``right``, ``charge``) and advances one tick.

Why it is built this way:

* The robot is *driven*, never teleported: a kinematic control body carries the commanded
  velocity and a `PivotJoint` plus a `GearJoint` (bias disabled, force limited, as ARGoS does
  with Chipmunk) pull the robot's body along.  Contacts are solved together with the joints,
  so a wall simply wins and the robot slides along it instead of sinking in.  Each tick is
  `SUBSTEPS` physics steps so that one step's advance (at most 5 / SUBSTEPS mm) bounds how far
  the robot can overlap a wall before the contact pushes back: penetration stays below 1 mm.
* Chipmunk keeps hidden solver state (cached contact and joint impulses for warm starting,
  and a pending position correction inside the body), none of which pymunk can read or
  write.  `save()` therefore puts the world into a *canonical* state -- the robot's shape
  re-inserted, new joints, the body's pending correction cleared, from the saved numbers --
  and `restore()` builds the same canonical state, so a restored world continues bit for
  bit like the original did after the save.  That costs ~5 us instead of ~1 ms for
  `Space.copy()`, and only the robot is touched: the static arena never is.
* An IR ray is cast only when it can reach an obstacle (one point query finds the obstacles
  within reach and their tangent lines; see `_obstacle_planes`): in open floor no ray is
  cast at all, next to a wall only the rays facing it are.
* The robot's physics (placing it, driving it, stepping, the sensors' queries) sits behind
  one door, `khepera_chipmunk.open_physics`: direct calls into pymunk's compiled Chipmunk
  (the same C calls with the same arguments in the same order as through pymunk's wrappers,
  so the same numbers, without their Python overhead; a planning decision is ~2,000 ticks),
  or pymunk's public API when its private module is missing or differs.
* Noise is a pure function of (seed, tick) (`khepera_noise`), so the snapshot is a handful
  of floats and the tick counter.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import Mapping

import numpy as np
import pymunk

from bndsl.runtime.worlds.khepera_chipmunk import ShapeGrid, open_physics
from bndsl.runtime.worlds.khepera_layouts import Box, Disc, Layout, get_layout
from bndsl.runtime.worlds.khepera_reach import ReachabilityGrid
from bndsl.runtime.worlds.khepera_noise import DEFAULT_NOISE, NO_NOISE, NoiseConfig, NoiseTable
from bndsl.runtime.worlds.khepera_sensors import (
    IR_MAX,
    IR_RANGE,
    LIGHT_D0,
    LIGHT_DARK,
    LIGHT_SPAN,
    ir_response,
    sensor_frames,
)

ROBOT_RADIUS = 27.5
WHEEL_BASE = 53.0
MOTOR_LIMIT = 10.0
MM_PER_SPEED_UNIT = 0.5          # speed 10 is 5 mm per tick (Khepera Simulator 2.0)
SUBSTEPS = 6
ROBOT_MASS = 1.0
DRIVE_FORCE = 100.0              # how hard the wheels pull the body towards the command
TURN_TORQUE = 20000.0
FRICTION = 0.3
IR_INSET = 2.0                   # rays start this far inside the rim, so a sensor pressed
IR_RAY = IR_RANGE + IR_INSET     # against a wall still sees it
IR_REACH = ROBOT_RADIUS + IR_RANGE + 0.5   # no ray end is farther than this from the centre

ROBOT_CATEGORY = 0b10
SENSE_FILTER = pymunk.ShapeFilter(mask=pymunk.ShapeFilter.ALL_MASKS() ^ ROBOT_CATEGORY)

INPUT_NAMES = ("ir", "light", "battery", "light_dist", "in_area")
OUTPUT_NAMES = ("left", "right", "charge")


@dataclass(frozen=True)
class Pose:
    """The robot's centre (mm) and heading (radians, 0 along +x, counter-clockwise)."""

    x: float
    y: float
    heading: float


@dataclass(frozen=True)
class BatteryModel:
    """Battery bookkeeping, in battery units per tick.

    Each tick the battery loses ``idle_drain`` plus ``motion_drain`` scaled by the wheel
    effort (|left| + |right|) / 20, so it falls strictly while the robot is not charging;
    while the robot's centre is in the recharge area and the ``charge`` output is on it also
    gains ``charge_rate``.  The level stays within [0, capacity]; an empty battery stops the
    motors."""

    capacity: float = 1000.0
    initial: float = 450.0
    idle_drain: float = 0.005
    motion_drain: float = 0.03
    charge_rate: float = 2.0

    def next_level(self, level: float, left: float, right: float, charging: bool) -> float:
        level -= self.idle_drain + self.motion_drain * (abs(left) + abs(right)) / (2.0 * MOTOR_LIMIT)
        if charging:
            level += self.charge_rate
        return min(self.capacity, max(0.0, level))


@dataclass(frozen=True)
class Snapshot:
    """Everything that determines the world's future: the robot's motion state, the battery
    and the tick (which also addresses the noise).  Plain floats, cheap to keep per node."""

    x: float
    y: float
    angle: float
    vx: float
    vy: float
    angular_velocity: float
    battery: float
    tick: int

    @property
    def pose(self) -> Pose:
        return Pose(self.x, self.y, self.angle)


def _clamp(value: float, low: float, high: float) -> float:
    return low if value < low else high if value > high else value


class KheperaWorld:
    """A Khepera robot in a walled arena (see the module docstring for the design).

    ``reset()`` places the robot (a given pose, or a random collision-free one drawn from
    the seed); ``observe()`` reads the sensors of the current tick; ``act(outputs)`` runs one
    tick; ``save()`` / ``restore()`` snapshot and rewind it exactly."""

    input_names = INPUT_NAMES
    output_names = OUTPUT_NAMES

    def __init__(
        self,
        layout: str | Layout = "paper",
        *,
        seed: int = 0,
        pose: Pose | None = None,
        noise: NoiseConfig = DEFAULT_NOISE,
        battery: BatteryModel = BatteryModel(),
        substeps: int = SUBSTEPS,
        physics: str = "auto",
    ) -> None:
        self.layout = get_layout(layout) if isinstance(layout, str) else layout
        self.physics_kind = physics
        self.noise = noise
        self.battery_model = battery
        self.substeps = int(substeps)
        self._dt = 1.0 / self.substeps
        self._frames = sensor_frames(ROBOT_RADIUS)
        self.space = build_arena(self.layout)
        grid = ShapeGrid(self.space, IR_REACH)
        control = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        robot = pymunk.Body(ROBOT_MASS, pymunk.moment_for_circle(ROBOT_MASS, 0.0, ROBOT_RADIUS))
        shape = pymunk.Circle(robot, ROBOT_RADIUS)
        shape.friction = FRICTION
        shape.filter = pymunk.ShapeFilter(categories=ROBOT_CATEGORY)
        self.space.add(control, robot)
        self._body = robot
        self.physics = open_physics(physics, self.space, control, robot, shape, grid, SENSE_FILTER,
                                    DRIVE_FORCE, TURN_TORQUE)
        self.reset(seed=seed, pose=pose)

    # --- construction -------------------------------------------------------------------

    # --- the host interface ---------------------------------------------------------------

    def reset(self, seed: int | None = None, pose: Pose | None = None, battery: float | None = None) -> None:
        """Start a new run: ``pose`` (or a random free pose drawn from ``seed``), a full
        initial battery (or ``battery``), tick 0, and the noise stream of ``seed``."""
        if seed is not None:
            self.seed = int(seed)
        elif not hasattr(self, "seed"):
            self.seed = 0
        if pose is None:
            pose = start_poses(self.layout, 1, self.seed)[0]
        if getattr(self, "_noise_table", None) is None or self._noise_table.seed != self.seed:
            self._noise_table = NoiseTable(self.seed)      # the same seed keeps its table
        self.battery = float(self.battery_model.initial if battery is None else battery)
        self.tick = 0
        self._observation: dict | None = None
        self._place(pose.x, pose.y, pose.heading, 0.0, 0.0, 0.0)

    def _place(self, x: float, y: float, angle: float, vx: float, vy: float, w: float) -> None:
        physics = self.physics
        physics.place(x, y, angle, vx, vy, w)
        self._xya = physics.pose()
        """The robot's centre and heading (unwrapped) now: read once after every place and
        every tick, since nothing else moves the robot."""

    @property
    def pose(self) -> Pose:
        x, y, angle = self._xya
        return Pose(x, y, math.atan2(math.sin(angle), math.cos(angle)))

    def centre(self) -> tuple[float, float]:
        """The robot's centre (mm)."""
        x, y, _ = self._xya
        return x, y

    def in_area(self) -> bool:
        x, y, _ = self._xya
        return self.layout.in_area(x, y)

    def light_distance(self) -> float:
        x, y, _ = self._xya
        lx, ly = self.layout.light
        return math.hypot(lx - x, ly - y)

    def _obstacle_planes(self, x: float, y: float) -> list[tuple[float, float, float, float]] | None:
        """For each obstacle within reach of an IR ray, its point nearest the robot's centre
        and the unit normal pointing from the centre to it.  Every obstacle is convex, so it
        lies beyond that tangent line, and a ray whose end stays on the robot's side of every
        line cannot hit anything: it reads 0 without being cast (the same reading, cheaper).
        None (cast every ray) when the robot overlaps an obstacle so deeply that a ray could
        start beyond a tangent line.  The hits are ``space.point_query((x, y), IR_REACH,
        SENSE_FILTER)``'s, found through a grid of the static shapes near each cell
        (`khepera_chipmunk.ShapeGrid`)."""
        return self.physics.planes(x, y, ROBOT_RADIUS - IR_INSET)

    def observe(self) -> dict:
        """The program's inputs at the current tick (cached until the next `act`)."""
        if self._observation is not None:
            return self._observation
        x, y, angle = self._xya
        c, s = math.cos(angle), math.sin(angle)
        lx, ly = self.layout.light
        planes = self._obstacle_planes(x, y)
        cast = self.physics.first_alpha
        ir = [0.0] * len(self._frames)
        light: list[float] = []
        for index, (mx, my, fx, fy) in enumerate(self._frames):
            px, py = x + c * mx - s * my, y + s * mx + c * my
            dx, dy = c * fx - s * fy, s * fx + c * fy
            if planes != []:                     # something within reach: this ray's turn
                ex, ey = px + dx * IR_RANGE, py + dy * IR_RANGE
                reaches = planes is None
                if planes:
                    for qx, qy, nx, ny in planes:
                        if (ex - qx) * nx + (ey - qy) * ny >= 0.0:
                            reaches = True
                            break
                if reaches:
                    alpha = cast((px - dx * IR_INSET, py - dy * IR_INSET), (ex, ey))
                    if alpha is not None:
                        ir[index] = ir_response(alpha * IR_RAY - IR_INSET)
            rx, ry = lx - px, ly - py
            d = math.hypot(rx, ry)
            cosine = (dx * rx + dy * ry) / d if d > 0.0 else 1.0
            # `light_response(d, cosine)`, inlined (the same expression, so the same bits):
            light.append(LIGHT_DARK - LIGHT_SPAN * (LIGHT_D0 / (LIGHT_D0 + d)) * (1.0 + cosine) * 0.5)
        noise = self.noise
        if noise.ir > 0.0 or noise.light > 0.0:
            row = self._noise_table.row(self.tick)
            # `_clamp`, written out: two comparisons per reading instead of a call
            if noise.ir > 0.0:
                k = noise.ir
                ir = [0.0 if (t := v + k * z) < 0.0 else IR_MAX if t > IR_MAX else t for v, z in zip(ir, row[0:8])]
            if noise.light > 0.0:
                k = noise.light
                light = [0.0 if (t := v + k * z) < 0.0 else LIGHT_DARK if t > LIGHT_DARK else t
                         for v, z in zip(light, row[8:16])]
        self._observation = {
            "ir": ir,
            "light": light,
            "battery": self.battery,
            "light_dist": math.hypot(lx - x, ly - y),
            "in_area": self.layout.in_area(x, y),
        }
        return self._observation

    def act(self, outputs: Mapping[str, float | bool]) -> bool:
        """Apply the program's outputs for one tick: wheel speeds (clamped to -10..10, scaled
        by motor noise, zero on an empty battery) and the charger; then advance the tick.
        True when the battery charged in it (the charger on in the recharge area)."""
        left = _clamp(float(outputs.get("left", 0.0)), -MOTOR_LIMIT, MOTOR_LIMIT)
        right = _clamp(float(outputs.get("right", 0.0)), -MOTOR_LIMIT, MOTOR_LIMIT)
        if self.battery <= 0.0:
            left = right = 0.0
        elif self.noise.motor > 0.0:
            row = self._noise_table.row(self.tick)
            left *= 1.0 + self.noise.motor * row[16]
            right *= 1.0 + self.noise.motor * row[17]
        x, y, angle = self._xya
        charging = bool(outputs.get("charge", False)) and self.layout.in_area(x, y)
        speed = MM_PER_SPEED_UNIT * 0.5 * (left + right)
        self._xya = self.physics.advance(speed * math.cos(angle), speed * math.sin(angle),
                                         MM_PER_SPEED_UNIT * (right - left) / WHEEL_BASE, self._dt, self.substeps)
        self.battery = self.battery_model.next_level(self.battery, left, right, charging)
        self.tick += 1
        self._observation = None
        return charging

    # --- snapshots ------------------------------------------------------------------------

    def capture(self) -> Snapshot:
        """The current state as a snapshot, without touching the simulation.  Restoring it
        continues like this world *would after a `save()`*; use `save()` when the original
        must continue identically too."""
        x, y, angle = self._xya
        vx, vy, w = self.physics.velocity()
        return Snapshot(x, y, angle, vx, vy, w, self.battery, self.tick)

    def save(self) -> Snapshot:
        """Snapshot the world and put it in the canonical state the snapshot restores to, so
        that this world and any world restored from the snapshot continue identically."""
        snapshot = self.capture()
        self.restore(snapshot)
        return snapshot

    def restore(self, snapshot: Snapshot) -> None:
        """Rewind to ``snapshot`` (taken from this world or another one of the same layout)."""
        self._place(snapshot.x, snapshot.y, snapshot.angle, snapshot.vx, snapshot.vy, snapshot.angular_velocity)
        self.battery = snapshot.battery
        self.tick = snapshot.tick
        self._observation = None

    # --- geometry queries used by tests, plots and the start-pose sampler -----------------

    def clearance(self) -> float:
        """Distance (mm) from the robot's rim to the nearest wall or obstacle; negative when
        they overlap, capped at `IR_RANGE` when nothing is near."""
        return obstacle_clearance(self.space, self._body.position, ROBOT_RADIUS)


def build_arena(layout: Layout) -> pymunk.Space:
    """A space holding the layout's walls and obstacles as static shapes (no robot)."""
    space = pymunk.Space()
    space.solver_mode = pymunk.space.SolverMode.BASELINE   # the same contact order everywhere
    static = space.static_body
    for item in layout.walls() + layout.obstacles:
        if isinstance(item, Box):
            shape = pymunk.Poly(static, item.vertices())
        elif isinstance(item, Disc):
            shape = pymunk.Circle(static, item.radius, (item.x, item.y))
        else:  # pragma: no cover - layouts hold only boxes and discs
            raise TypeError(f"unknown obstacle {item!r}")
        shape.friction = FRICTION
        space.add(shape)
    return space


def obstacle_clearance(space: pymunk.Space, point: tuple[float, float], radius: float) -> float:
    """Distance from a disc of ``radius`` at ``point`` to the nearest static shape (capped)."""
    hit = space.point_query_nearest(point, IR_RANGE + radius, SENSE_FILTER)
    return IR_RANGE if hit is None else hit.distance - radius


@lru_cache(maxsize=16)
def reachability(layout: Layout) -> ReachabilityGrid:
    """Where the robot's disc can reach the recharge area from (`khepera_reach`), per layout."""
    return ReachabilityGrid(layout, ROBOT_RADIUS)


def start_poses(layout: str | Layout, count: int, seed: int, *, margin: float = 40.0,
                lamp_distance: tuple[float, float] | None = None) -> list[Pose]:
    """``count`` random start poses, the same for the same (layout, seed): the centre is at
    least ``margin`` mm from every wall and obstacle, outside the recharge area, where the
    robot's disc can reach the area (`reachability`; a pose that fails is drawn again) and,
    with ``lamp_distance`` (low, high), at a distance from the lamp in [low, high); the
    heading is uniform.  Both experiment conditions start from these poses."""
    layout = get_layout(layout) if isinstance(layout, str) else layout
    space = build_arena(layout)
    grid = reachability(layout)
    rng = np.random.default_rng((int(seed), 0x5EED))
    poses: list[Pose] = []
    while len(poses) < count:
        x, y, u = rng.uniform(0.0, 1.0, 3).tolist()
        x, y = x * layout.size, y * layout.size
        if layout.in_area(x, y):
            continue
        if lamp_distance is not None and not (lamp_distance[0] <= math.dist((x, y), layout.light) < lamp_distance[1]):
            continue
        if obstacle_clearance(space, (x, y), ROBOT_RADIUS + margin) < 0.0:
            continue
        if not grid.reachable(x, y):
            continue
        poses.append(Pose(x, y, (u * 2.0 - 1.0) * math.pi))
    return poses


def noise_free(world: KheperaWorld) -> KheperaWorld:
    """A noise-free twin of ``world`` (same layout, battery model and physics), e.g. a
    planner's model of it; its state is set with `restore(world.capture())`."""
    return KheperaWorld(world.layout, seed=world.seed, noise=NO_NOISE, battery=world.battery_model,
                        substeps=world.substeps, pose=world.pose, physics=world.physics_kind)
