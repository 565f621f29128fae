"""`bnc run --world khepera`: the Khepera simulator as a `World` for the run loop.

The host checks that the program's inputs and outputs are ones the robot has, turns the
simulator's readings into `Observation`s, keeps the run's history (poses, battery, the
selected behavior and whether the robot charged, per tick) for the summary and the plots,
and hands the planner a `KheperaModel` started from the real world's current state.

World options (``-W KEY=VALUE``):

* ``layout``  -- arena name (`khepera_layouts.LAYOUTS`) or ``random:SEED``, default ``paper``;
* ``density`` -- the share of the floor a ``random:SEED`` layout covers (default 0.10);
* ``noise``   -- ``on`` (default: `DEFAULT_NOISE`) or ``off``;
* ``battery`` -- the initial battery level (default `BatteryModel.initial`);
* ``pose``    -- ``X,Y,HEADING_DEG`` start pose; by default a random free pose from the seed;
* ``plan_step`` -- ticks a planned behavior runs per plan step in the forward model
  (default `PLAN_STEP_TICKS`; see `khepera_model`);
* ``physics`` -- ``auto`` (default), ``chipmunk`` or ``pymunk``: how the robot's physics
  reaches Chipmunk (`khepera_chipmunk.open_physics`; the same numbers either way);
* ``starts`` -- where random start poses are drawn: ``anywhere`` (default) or ``local``,
  250-750 mm from the lamp (`LOCAL_STARTS`, the paper's local comparison; spec/khepera.md).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any, Mapping

from bndsl import ir
from bndsl.runtime.forward_model import Observation, Outputs
from bndsl.runtime.worlds import World
from bndsl.runtime.worlds.khepera import (ROBOT_RADIUS, BatteryModel, KheperaWorld, Pose, build_arena, noise_free,
                                          obstacle_clearance, start_poses)
from bndsl.runtime.worlds.khepera_chipmunk import PHYSICS
from bndsl.runtime.worlds.khepera_layouts import LAYOUTS, get_layout, is_random, parse_density, parse_seed
from bndsl.runtime.worlds.khepera_model import KheperaModel
from bndsl.runtime.worlds.khepera_noise import DEFAULT_NOISE, NO_NOISE, NoiseConfig

INPUT_TYPES = {
    "ir": ir.ValueType(ir.REAL, 8),
    "light": ir.ValueType(ir.REAL, 8),
    "battery": ir.ValueType(ir.REAL),
    "light_dist": ir.ValueType(ir.REAL),
    "in_area": ir.ValueType(ir.BOOL),
}
OUTPUT_TYPES = {"left": ir.REAL, "right": ir.REAL, "charge": ir.BOOL}
OPTIONS = ("layout", "density", "noise", "battery", "pose", "plan_step", "physics", "starts")
STARTS = {"anywhere": None, "local": (250.0, 750.0)}
"""Lamp-distance ranges of the random start poses (None: the whole arena)."""
LOCAL_STARTS = STARTS["local"]
SCENARIOS = {"task": {}, "local": {"starts": "local"}}
"""`bnc experiment --scenario NAME`: the world options each named comparison sets."""
PLAN_STEP_TICKS = 4
STOP_BATTERY_EMPTY = "battery_empty"


@dataclass
class History:
    """One entry per tick that ran: where the robot was *before* the tick's action, what
    ran and whether the battery charged during it (``x`` and ``y`` have one more entry:
    the final position)."""

    x: list[float] = field(default_factory=list)
    y: list[float] = field(default_factory=list)
    battery: list[float] = field(default_factory=list)
    selected: list[int | None] = field(default_factory=list)
    charged: list[bool] = field(default_factory=list)

    def first_recharge(self) -> tuple[int, int] | None:
        """(tick, selections up to and including it) of the first tick that charged."""
        selections = 0
        for tick, (selected, charged) in enumerate(zip(self.selected, self.charged)):
            selections += selected is not None
            if charged:
                return tick, selections
        return None


def check_interface(network: ir.Network) -> None:
    """`ValueError` unless every input and output of ``network`` is one the robot has."""
    for declared in network.inputs:
        expected = INPUT_TYPES.get(declared.name)
        if expected is None:
            raise ValueError(f"the khepera world has no input `{declared.name}` (it supplies: {', '.join(INPUT_TYPES)})")
        if declared.type != expected:
            raise ValueError(f"input `{declared.name}` must be `{expected}` in the khepera world, not `{declared.type}`")
    for output in network.outputs:
        base = OUTPUT_TYPES.get(output.name)
        if base is None:
            raise ValueError(f"the khepera world has no output `{output.name}` (it reads: {', '.join(OUTPUT_TYPES)})")
        if output.type.base != base:
            raise ValueError(f"output `{output.name}` must be `{base}` in the khepera world")


def parse_options(options: Mapping[str, str]) -> dict[str, Any]:
    """The world options as keyword values for `KheperaHost` (`ValueError` on bad ones)."""
    unknown = sorted(set(options) - set(OPTIONS))
    if unknown:
        raise ValueError(f"unknown khepera world option `{unknown[0]}` (known: {', '.join(OPTIONS)})")
    parsed: dict[str, Any] = {}
    if "layout" in options:
        if is_random(options["layout"]):
            parse_seed(options["layout"])
        elif options["layout"] not in LAYOUTS:
            raise ValueError(f"unknown layout `{options['layout']}` (known: {', '.join(sorted(LAYOUTS))}, random:SEED)")
        parsed["layout"] = options["layout"]
    if "density" in options:
        if not is_random(options.get("layout", "")):
            raise ValueError("density applies to random layouts only (--layout random:SEED)")
        parsed["density"] = parse_density(options["density"])
    if "noise" in options:
        if options["noise"] not in ("on", "off"):
            raise ValueError(f"noise must be `on` or `off`, not `{options['noise']}`")
        parsed["noise"] = DEFAULT_NOISE if options["noise"] == "on" else NO_NOISE
    if "battery" in options:
        try:
            level = float(options["battery"])
        except ValueError:
            raise ValueError(f"battery must be a number, not `{options['battery']}`") from None
        if not 0.0 <= level <= BatteryModel().capacity:
            raise ValueError(f"battery must be within 0..{BatteryModel().capacity:g}")
        parsed["battery"] = dataclasses.replace(BatteryModel(), initial=level)
    if "pose" in options:
        try:
            x, y, heading = (float(part) for part in options["pose"].split(","))
        except ValueError:
            raise ValueError(f"pose must be X,Y,HEADING_DEG, not `{options['pose']}`") from None
        if not all(map(math.isfinite, (x, y, heading))):
            raise ValueError(f"pose must be finite numbers X,Y,HEADING_DEG, not `{options['pose']}`")
        parsed["pose"] = Pose(x, y, math.radians(heading))
    if "plan_step" in options:
        try:
            parsed["plan_step"] = int(options["plan_step"])
        except ValueError:
            parsed["plan_step"] = 0
        if parsed["plan_step"] < 1:
            raise ValueError(f"plan_step must be a positive integer, not `{options['plan_step']}`")
    if "starts" in options:
        if options["starts"] not in STARTS:
            raise ValueError(f"starts must be one of {', '.join(STARTS)}, not `{options['starts']}`")
        if "pose" in options:
            raise ValueError("give either a start pose or where start poses are drawn (starts), not both")
        parsed["starts"] = options["starts"]
    if "physics" in options:
        if options["physics"] not in PHYSICS:
            raise ValueError(f"physics must be one of {', '.join(PHYSICS)}, not `{options['physics']}`")
        parsed["physics"] = options["physics"]
    return parsed


def free_pose(layout, pose: Pose) -> bool:
    """Whether the robot's disc at ``pose`` lies inside the arena and clear of every obstacle."""
    inside = all(ROBOT_RADIUS <= v <= layout.size - ROBOT_RADIUS for v in (pose.x, pose.y))
    return inside and obstacle_clearance(build_arena(layout), (pose.x, pose.y), ROBOT_RADIUS) >= 0.0


class KheperaHost(World):
    """The Khepera world behind the run loop (see the module docstring)."""

    inputs = INPUT_TYPES
    scenarios = SCENARIOS
    """The named comparisons of `bnc experiment --scenario` (world options each sets)."""
    default_until = "recharge_battery"
    """The paper's task: an episode lasts until the robot first recharges."""

    def __init__(
        self,
        network: ir.Network,
        *,
        layout: str = "paper",
        density: float | None = None,
        noise: NoiseConfig = DEFAULT_NOISE,
        battery: BatteryModel = BatteryModel(),
        pose: Pose | None = None,
        plan_step: int = PLAN_STEP_TICKS,
        physics: str = "auto",
        starts: str = "anywhere",
    ) -> None:
        check_interface(network)
        self.starts = STARTS[starts]
        self.network = network
        self.plan_step = plan_step
        self.start_pose = pose
        arena = get_layout(layout, density)
        if pose is not None and not free_pose(arena, pose):
            raise ValueError(f"pose {pose.x:g},{pose.y:g} puts the robot outside the {arena.size:g} mm arena or "
                             f"into an obstacle of layout `{layout}`")
        self.simulator = KheperaWorld(arena, noise=noise, battery=battery, pose=pose, physics=physics)
        self.model_simulator = noise_free(self.simulator)
        self.counts = tuple(network.init)
        declared = tuple(i.name for i in network.inputs)
        self.input_names = None if set(declared) == set(INPUT_TYPES) else declared
        """The inputs to hand over when the program declares only some (None: all)."""
        self.history = History()

    def start(self, seed: int) -> Pose:
        """The pose a run with ``seed`` starts from (the given one, or drawn from the seed)."""
        if self.start_pose is not None:
            return self.start_pose
        return start_poses(self.simulator.layout, 1, seed, lamp_distance=self.starts)[0]

    def reset(self, seed: int) -> None:
        self.simulator.reset(seed=seed, pose=self.start(seed))
        self.history = History()
        x, y = self.simulator.centre()
        self.history.x.append(x)
        self.history.y.append(y)

    def observe(self) -> Observation:
        readings = self.simulator.observe()
        if self.input_names is not None:
            readings = {name: readings[name] for name in self.input_names}
        return Observation(readings, self.counts)

    def act(self, outputs: Outputs, selected: int | None) -> None:
        simulator, history = self.simulator, self.history
        history.battery.append(simulator.battery)
        history.charged.append(simulator.act(outputs))
        x, y = simulator.centre()
        history.x.append(x)
        history.y.append(y)
        history.selected.append(selected)

    def position(self) -> tuple[float, float]:
        """The robot's centre (mm), for the livelock check."""
        return self.history.x[-1], self.history.y[-1]

    def done(self) -> str | None:
        return STOP_BATTERY_EMPTY if self.simulator.battery <= 0.0 else None

    def forward_model(self) -> KheperaModel:
        return KheperaModel(self.model_simulator, self.simulator.capture(), self.counts, self.plan_step,
                            self.input_names)

    def draw(self, ax) -> None:
        """The arena and the robot's path so far (plots, the paper's Figure 10)."""
        from bndsl.runtime.plots import draw_arena, draw_path

        draw_arena(ax, self.simulator.layout)
        draw_path(ax, self.history.x, self.history.y)

    def series(self) -> dict[str, list[float]]:
        """The battery level of every tick, drawn beside the activations."""
        return {"battery": list(self.history.battery)}

    def summary(self) -> dict[str, Any]:
        history, simulator = self.history, self.simulator
        first = history.first_recharge()
        travelled = sum(math.hypot(x1 - x0, y1 - y0) for x0, y0, x1, y1 in
                        zip(history.x, history.y, history.x[1:], history.y[1:]))
        pose = simulator.pose
        return {
            "layout": simulator.layout.name,
            "start": [history.x[0], history.y[0]] if history.x else None,
            "final_pose": [pose.x, pose.y, math.degrees(pose.heading)],
            "battery": simulator.battery,
            "distance_mm": travelled,
            "first_recharge_tick": None if first is None else first[0],
            "selections_to_recharge": None if first is None else first[1],
        }


def create(network: ir.Network, **options: str) -> KheperaHost:
    """The ``khepera`` world with the ``-W`` options of the module docstring."""
    return KheperaHost(network, **parse_options(options))
