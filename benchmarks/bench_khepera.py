"""The Khepera world: simulated ticks per second and time per planning decision.

Figures (each the best CPU time of a few repeats: the machine is shared):

* world ticks/s -- `observe` + `act` with a fixed command, in open floor and along a wall;
* closed-loop ticks/s -- world + interpreter (the run loop of `bnc run`, no planning);
* save / restore vs `Space.copy()` -- the per-node cost the forward model avoids;
* ms per planning decision -- a breadth-2 / depth-8 behavior search tree with the world
  model, from a pose 500 mm from the lamp (two behaviors executable, so the tree is full),
  for 1 and `PLAN_STEP_TICKS` ticks per plan step.

Targets (issue 5): >= 10,000 closed-loop ticks/s; <= 50 ms per decision.
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

import bndsl
from bndsl.runtime.interpreter import Interpreter
from bndsl.runtime.planner import Planner
from bndsl.runtime.runner import run
from bndsl.runtime.worlds.khepera import KheperaWorld, Pose
from bndsl.runtime.worlds.khepera_host import PLAN_STEP_TICKS, KheperaHost

EXAMPLE = Path(__file__).resolve().parent.parent / "examples" / "khepera.bn"
TARGET_TICKS_PER_SECOND = 10_000
TARGET_MS_PER_DECISION = 50.0
PLANNING_POSE = Pose(500.0, 600.0, 0.3)


def best_of(repeats: int, function) -> float:
    """The smallest CPU time of this process over ``repeats`` calls: on a shared machine
    wall-clock time mostly measures the other processes (the load average is printed)."""
    best = float("inf")
    for _ in range(repeats):
        started = time.process_time()
        function()
        best = min(best, time.process_time() - started)
    return best


def world_ticks_per_second(pose: Pose, ticks: int = 5000) -> float:
    world = KheperaWorld("paper", pose=pose)
    command = {"left": 4.0, "right": 4.0, "charge": False}

    def drive():
        world.restore(world.save())
        for _ in range(ticks):
            world.observe()
            world.act(command)
            if world.clearance() < 2.0:       # keep it on its course: back to the start
                world.reset(pose=pose)
    return ticks / best_of(3, drive)


def closed_loop_ticks_per_second(network, ticks: int = 5000) -> float:
    interpreter = Interpreter(network)
    seconds = best_of(3, lambda: run(network, KheperaHost(network), interpreter=interpreter, seed=4, max_ticks=ticks))
    return ticks / seconds


def snapshot_costs() -> tuple[float, float, float]:
    world = KheperaWorld("paper", pose=PLANNING_POSE)
    n = 2000
    snapshot = world.capture()
    save = best_of(3, lambda: [world.save() for _ in range(n)]) / n
    restore = best_of(3, lambda: [world.restore(snapshot) for _ in range(n)]) / n
    copy = best_of(3, lambda: [world.space.copy() for _ in range(20)]) / 20
    return save, restore, copy


def decision_ms(network, plan_step: int, decisions: int = 5) -> tuple[float, int]:
    interpreter = Interpreter(network)
    host = KheperaHost(network, pose=PLANNING_POSE, plan_step=plan_step)
    host.reset(0)
    planner = Planner(interpreter, host.forward_model(), network.plan)
    state = interpreter.initial_state()
    tree = planner.build(state)
    seconds = best_of(decisions, lambda: planner.build(state))
    return seconds * 1000.0, tree.nodes


def main() -> int:
    network = bndsl.load(EXAMPLE)
    print(f"Khepera world (CPU time, best of 3; load average {os.getloadavg()[0]:.1f})")
    open_floor = world_ticks_per_second(Pose(500.0, 800.0, 0.0))
    wall = world_ticks_per_second(Pose(100.0, 40.0, 0.0))
    closed = closed_loop_ticks_per_second(network)
    print(f"{'world only, open floor':<34} {open_floor:>10.0f} ticks/s")
    print(f"{'world only, along a wall':<34} {wall:>10.0f} ticks/s")
    print(f"{'closed loop (world + network)':<34} {closed:>10.0f} ticks/s   target >= {TARGET_TICKS_PER_SECOND}")
    save, restore, copy = snapshot_costs()
    print(f"{'save (canonical snapshot)':<34} {save * 1e6:>10.1f} us")
    print(f"{'restore':<34} {restore * 1e6:>10.1f} us")
    print(f"{'Space.copy() for comparison':<34} {copy * 1e6:>10.1f} us   ({copy / restore:.0f}x a restore)")
    print("planning decision, breadth 2 / depth 8, world forward model (CPU time, best of 5)")
    decisions = {}
    for step in sorted({1, PLAN_STEP_TICKS}):
        ms, nodes = decision_ms(network, step)
        decisions[step] = ms
        print(f"{f'{step} tick(s) per plan step':<34} {ms:>10.1f} ms   {nodes} nodes, {ms * 1000 / nodes:.0f} us/node")
    print(f"closed loop >= {TARGET_TICKS_PER_SECOND} ticks/s: {'met' if closed >= TARGET_TICKS_PER_SECOND else 'NOT met'}")
    for step, ms in decisions.items():
        verdict = "met" if ms <= TARGET_MS_PER_DECISION else "NOT met"
        print(f"decision <= {TARGET_MS_PER_DECISION:.0f} ms at {step} tick(s) per plan step: {verdict}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
