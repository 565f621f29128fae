"""What a trace says about the world: its static scene (header) and its state per tick.

A world may describe itself (spec/worlds.md): ``scene()`` returning a JSON-ready
dictionary with a ``kind`` key, and ``state()`` returning one per tick, both called by the
trace writer (``state()`` before the tick's action, so it shows what the network observed).  The
worlds shipped here are described from outside when they have no such methods:

- Khepera (`khepera_host.KheperaHost`): the arena (walls' size, obstacles, lamp,
  recharge area), the robot's radius and its IR sensors' mounting (position on the rim
  and direction, robot frame, x forward) and range; per tick the pose (mm, heading in
  radians), battery, IR readings, distance to the light and whether it is in the area.
- symbolic (`symbolic.SymbolicWorld`): the state propositions and their initial counts;
  per tick every state proposition's count.
- anything else: ``{"kind": "opaque", "world": NAME}``; the viewer then shows the true
  propositions that every tick record holds, and a world's own ``state()`` as JSON (or, when
  it has a ``text`` string, an ASCII rendering, as that text).

A world's own scene with a ``grid`` (spec/worlds.md section 5; the MiniGrid hosts) is drawn
as a grid of cells with its objects and the agent.
"""

from __future__ import annotations

from typing import Any

from bndsl import ir


def world_scene(world: Any, name: str) -> dict[str, Any]:
    hook = getattr(world, "scene", None)
    scene = hook() if callable(hook) else None      # a `worlds.BoundWorld` answers None for the world
    if scene is not None:
        return {"kind": "custom", **dict(scene)}
    simulator = getattr(world, "simulator", None)
    if simulator is not None and hasattr(simulator, "layout"):
        return khepera_scene(simulator, getattr(world, "network", None))
    network = getattr(world, "network", None)
    if getattr(world, "static", False) and network is not None:
        return {"kind": "symbolic", "world": name,
                "propositions": [s.name for s in network.sensors if s.is_state],
                "init": {s.name: int(c) for s, c in zip(network.sensors, network.init) if s.is_state}}
    return {"kind": "opaque", "world": name}


def world_state(world: Any) -> dict[str, Any] | None:
    hook = getattr(world, "state", None)
    state = hook() if callable(hook) else None
    if state is not None:
        return dict(state)
    simulator = getattr(world, "simulator", None)
    if simulator is not None and hasattr(simulator, "layout"):
        pose = simulator.pose
        seen = simulator.observe()
        return {"x": pose.x, "y": pose.y, "heading": pose.heading, "battery": simulator.battery,
                "ir": list(seen["ir"]), "light_dist": seen["light_dist"], "in_area": seen["in_area"]}
    network = getattr(world, "network", None)
    counts = getattr(world, "counts", None)
    if network is not None and counts is not None:
        return {"counts": {s.name: int(c) for s, c in zip(network.sensors, counts) if s.is_state}}
    return None


def khepera_scene(simulator: Any, network: ir.Network | None) -> dict[str, Any]:
    from bndsl.runtime.worlds.khepera import ROBOT_RADIUS
    from bndsl.runtime.worlds.khepera_layouts import Box
    from bndsl.runtime.worlds.khepera_sensors import IR_MAX, IR_RANGE, sensor_frames

    layout = simulator.layout
    obstacles = []
    for item in layout.obstacles:
        if isinstance(item, Box):
            obstacles.append({"shape": "box", "x0": item.x0, "y0": item.y0, "x1": item.x1, "y1": item.y1})
        else:
            obstacles.append({"shape": "disc", "x": item.x, "y": item.y, "r": item.radius})
    return {
        "kind": "khepera",
        "layout": layout.name,
        "size": layout.size,
        "obstacles": obstacles,
        "light": list(layout.light),
        "area": list(layout.area),
        "robot_radius": ROBOT_RADIUS,
        "ir_range": IR_RANGE,
        "ir_max": IR_MAX,
        "ir_sensors": [list(frame) for frame in sensor_frames(ROBOT_RADIUS)],
        "near_light": near_light_radius(network),
    }


def near_light_radius(network: ir.Network | None) -> float | None:
    """R of the Khepera programs' ``sensor near_recharge_area = light_dist < R``, drawn as
    a dotted circle around the lamp; None when the program defines it otherwise."""
    if network is None:
        return None
    names = [i.name for i in network.inputs]
    for sensor in network.sensors:
        expr = sensor.expr
        if (sensor.name == "near_recharge_area" and isinstance(expr, ir.Binary) and expr.op in ("<", "<=")
                and isinstance(expr.left, ir.InputRef) and names[expr.left.index] == "light_dist"
                and isinstance(expr.right, ir.Const)):
            return float(expr.right.value)
    return None
