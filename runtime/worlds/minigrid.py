"""Hosts of the MiniGrid tasks (`examples/minigrid/*.bn`) for `--world gym:MiniGrid-...`.

Perception is computed from the full grid (`env.unwrapped`), not the agent's 7x7 view: the
question these programs answer is whether a behavior network sequences the task's steps,
not whether it explores.  Every input is a bool:

* ``carrying_key``, ``carrying_target``, ``hands_free`` -- what the agent holds;
* ``facing_key``, ``facing_door``, ``facing_target`` -- what is in the cell ahead (the door is
  the task's locked door while it is not open; the target the object the mission names);
* ``key_reachable``, ``door_reachable``, ``target_reachable``, ``goal_reachable`` -- whether a
  path (through closed, unlocked doors) leads next to it;
* ``door_open``, ``at_goal``.

The network acts through one output, ``skill`` (0: none), each a multi-step action taken
whole in one tick: 1 go to the nearest key, 2 pick up, 3 go to the locked door, 4 toggle
(open) the door ahead, 5 go onto the goal, 6 drop what is carried onto a free cell, 7 go to
the target.  Paths are breadth-first over (cell, direction), so a skill's steps are the
fewest that reach its cell, opening closed doors on the way.

`optimum` is the fewest primitive actions that solve the episode, by breadth-first search
over the task's states (agent cell and direction, what it carries, where the movable objects
lie, each door's state), capped at `OPTIMUM_STATES` (None beyond: the large grids).
"""

from __future__ import annotations

from collections import deque
from typing import Any, Callable

import minigrid  # noqa: F401  (registers the MiniGrid environments with Gymnasium)
from minigrid.core.world_object import Door, Goal, Key

from bndsl.runtime.worlds.minigrid_scene import agent, grid_objects, grid_scene

LEFT, RIGHT, FORWARD, PICKUP, DROP, TOGGLE = range(6)
DIRECTIONS = ((1, 0), (0, 1), (-1, 0), (0, -1))
SKILLS = {1: "go_to_key", 2: "pick_up", 3: "go_to_door", 4: "open_door", 5: "go_to_goal", 6: "drop",
          7: "go_to_target"}
INPUTS = ("carrying_key", "carrying_target", "hands_free", "facing_key", "facing_door", "facing_target",
          "key_reachable", "door_reachable", "target_reachable", "goal_reachable", "door_open", "at_goal")
OPTIMUM_STATES = 400_000


def _passable(cell) -> bool:
    """A cell the agent can walk into (a closed, unlocked door after opening it)."""
    return cell is None or cell.can_overlap() or (isinstance(cell, Door) and not cell.is_locked)


def _front(x: int, y: int, direction: int) -> tuple[int, int]:
    dx, dy = DIRECTIONS[direction]
    return x + dx, y + dy


class MiniGridHost:
    """Perception and skills shared by the MiniGrid tasks; a task says what its target is."""

    inputs = {name: "bool" for name in INPUTS}
    success = "goal"
    """How the episode is won: ``goal`` (step onto it), ``door`` (open it), ``pickup`` (hold
    the target)."""
    drops = True
    """Whether `optimum` considers dropping (never shorter where nothing must be put down)."""

    def __init__(self) -> None:
        self.door_at: tuple[int, int] | None = None

    def reset(self, env) -> None:
        """Remember where the task's locked door is (it stays there once opened)."""
        grid = getattr(env.unwrapped, "grid", None)
        if grid is None:
            name = env.spec.id if getattr(env, "spec", None) else type(env.unwrapped).__name__
            raise ValueError(f"{type(self).__name__} is a host for MiniGrid tasks, and `{name}` has no grid")
        self.door_at = next(((x, y) for x in range(grid.width) for y in range(grid.height)
                             if isinstance(grid.get(x, y), Door) and grid.get(x, y).is_locked), None)

    # --- perception -----------------------------------------------------------------------

    def target(self, env) -> Any:
        return getattr(env.unwrapped, "obj", None)

    def _door(self, env):
        return None if self.door_at is None else env.unwrapped.grid.get(*self.door_at)

    def perceive(self, env, observation) -> dict[str, bool]:
        game = env.unwrapped
        grid = game.grid
        carrying, target, door = game.carrying, self.target(env), self._door(env)
        ahead = grid.get(*_front(*game.agent_pos, game.agent_dir))
        near = self._reachable_neighbours(game)
        under = grid.get(*game.agent_pos)
        return {
            "carrying_key": isinstance(carrying, Key),
            "carrying_target": carrying is not None and carrying is target,
            "hands_free": carrying is None,
            "facing_key": isinstance(ahead, Key),
            "facing_door": ahead is not None and ahead is door and not door.is_open,
            "facing_target": ahead is not None and ahead is target,
            "key_reachable": any(isinstance(grid.get(*cell), Key) for cell in near),
            "door_reachable": self.door_at is not None and self.door_at in near and not door.is_open,
            "target_reachable": target is not None and any(grid.get(*cell) is target for cell in near),
            "goal_reachable": any(isinstance(grid.get(*cell), Goal) for cell in near),
            "door_open": door is not None and door.is_open,
            "at_goal": isinstance(under, Goal),
        }

    def _reachable_neighbours(self, game) -> set[tuple[int, int]]:
        """Cells next to a cell the agent can walk to (so: cells it can face)."""
        grid = game.grid
        start = tuple(int(v) for v in game.agent_pos)
        seen = {start}
        queue = deque([start])
        near: set[tuple[int, int]] = set()
        while queue:
            x, y = queue.popleft()
            for dx, dy in DIRECTIONS:
                cell = (x + dx, y + dy)
                if not (0 <= cell[0] < grid.width and 0 <= cell[1] < grid.height):
                    continue
                near.add(cell)
                if cell not in seen and _passable(grid.get(*cell)):
                    seen.add(cell)
                    queue.append(cell)
        return near

    # --- skills -----------------------------------------------------------------------------

    def action(self, env, outputs) -> list[int] | None:
        skill = int(round(float(outputs.get("skill", 0))))
        game = env.unwrapped
        grid = game.grid
        if skill == 1:
            return self.path_to(game, lambda cell: isinstance(cell, Key))
        if skill == 2:
            return [PICKUP]
        if skill == 3:
            door = self._door(env)
            return None if door is None else self.path_to(game, lambda cell: cell is door)
        if skill == 4:
            return [TOGGLE]
        if skill == 5:
            path = self.path_to(game, lambda cell: isinstance(cell, Goal))
            return None if path is None else path + [FORWARD]
        if skill == 6:
            return self.drop(game)
        if skill == 7:
            target = self.target(env)
            return None if target is None else self.path_to(game, lambda cell: cell is target)
        del grid
        return None

    def path_to(self, game, wanted: Callable[[Any], bool]) -> list[int] | None:
        """The fewest actions that leave the agent facing a cell holding what ``wanted``
        accepts ([] when it already does; None when no path leads there)."""
        grid = game.grid
        start = (int(game.agent_pos[0]), int(game.agent_pos[1]), int(game.agent_dir))
        parents: dict[tuple[int, int, int], tuple[tuple[int, int, int], tuple[int, ...]] | None] = {start: None}
        queue = deque([start])
        while queue:
            state = queue.popleft()
            x, y, direction = state
            ahead = _front(x, y, direction)
            if wanted(grid.get(*ahead)):
                actions: list[int] = []
                while parents[state] is not None:
                    state, step = parents[state]
                    actions[:0] = step
                return actions
            cell = grid.get(*ahead)
            moves = [((x, y, (direction - 1) % 4), (LEFT,)), ((x, y, (direction + 1) % 4), (RIGHT,))]
            if _passable(cell):
                step = (TOGGLE, FORWARD) if isinstance(cell, Door) and not cell.is_open else (FORWARD,)
                moves.append(((ahead[0], ahead[1], direction), step))
            for successor, step in moves:
                if successor not in parents:
                    parents[successor] = (state, step)
                    queue.append(successor)
        return None

    def drop(self, game) -> list[int] | None:
        """Turn to the nearest free floor cell (not a doorway) and drop onto it."""
        x, y, direction = int(game.agent_pos[0]), int(game.agent_pos[1]), int(game.agent_dir)
        for turns in ((), (LEFT,), (RIGHT,), (LEFT, LEFT)):
            facing = (direction + turns.count(RIGHT) - turns.count(LEFT)) % 4
            if game.grid.get(*_front(x, y, facing)) is None:
                return [*turns, DROP]
        return None

    # --- reports ------------------------------------------------------------------------------

    def key(self, env) -> Any:
        game = env.unwrapped
        carrying = game.carrying
        return (game.hash(), None if carrying is None else (carrying.type, carrying.color))

    def summary(self, env) -> dict[str, Any]:
        return {"mission": env.unwrapped.mission}

    def scene(self, env) -> dict[str, Any]:
        game = env.unwrapped
        return {"width": game.grid.width, "height": game.grid.height, "mission": game.mission,
                "grid": grid_scene(game)}

    def state(self, env) -> dict[str, Any]:
        game = env.unwrapped
        carrying = game.carrying
        return {"agent": agent(game), "carrying": None if carrying is None else f"{carrying.color} {carrying.type}",
                "objects": grid_objects(game)}

    def optimum(self, env) -> int | None:
        return shortest_solution(env.unwrapped, self.success, self.target(env), self.door_at, self.drops)


class DoorKey(MiniGridHost):
    """MiniGrid-DoorKey-*: pick up the key, open the locked door, step onto the goal."""

    success = "goal"
    drops = False


class Unlock(MiniGridHost):
    """MiniGrid-Unlock-v0: open the locked door."""

    success = "door"
    drops = False


class UnlockPickup(MiniGridHost):
    """MiniGrid-UnlockPickup-v0: open the locked door, put the key down, pick up the box."""

    success = "pickup"


class KeyCorridor(MiniGridHost):
    """MiniGrid-KeyCorridorS*R*: find the key behind closed doors, open the locked room,
    put the key down, pick up the ball."""

    success = "pickup"


# --- the optimum --------------------------------------------------------------------------


def shortest_solution(game, success: str, target, door_at, drops: bool) -> int | None:
    """The fewest primitive actions from the game's state to success (see the module
    docstring), or None when the search passes `OPTIMUM_STATES` states or finds none.

    The state is (x, y, direction, carried object or -1, each movable object's cell or
    None, each door's state 0 open / 1 closed / 2 locked); the transitions are MiniGrid's
    `step` for the six actions (a box toggled is destroyed, as MiniGrid does)."""
    grid = game.grid
    walls = set()
    movables: list[Any] = []
    movable_cells: list[tuple[int, int]] = []
    doors: list[Door] = []
    door_cells: list[tuple[int, int]] = []
    goals = set()
    for x in range(grid.width):
        for y in range(grid.height):
            cell = grid.get(x, y)
            if cell is None:
                continue
            if cell.type == "wall":
                walls.add((x, y))
            elif isinstance(cell, Door):
                doors.append(cell)
                door_cells.append((x, y))
            elif isinstance(cell, Goal):
                goals.add((x, y))
            elif cell.can_pickup():
                movables.append(cell)
                movable_cells.append((x, y))
    door_index = {cell: i for i, cell in enumerate(door_cells)}
    target_index = next((i for i, m in enumerate(movables) if m is target), -1)
    carrying = game.carrying
    movables_all = movables + ([carrying] if carrying is not None else [])
    positions = tuple(movable_cells) + ((None,) if carrying is not None else ())
    carried = len(movables) if carrying is not None else -1
    if carrying is not None and carrying is target:
        target_index = carried
    door_states = tuple(0 if d.is_open else 2 if d.is_locked else 1 for d in doors)
    locked_goal = door_index.get(door_at) if door_at is not None else None
    start = (int(game.agent_pos[0]), int(game.agent_pos[1]), int(game.agent_dir), carried, positions, door_states)
    colours = [m.color for m in movables_all]
    is_key = [isinstance(m, Key) for m in movables_all]
    is_box = [m.type == "box" for m in movables_all]
    actions = (LEFT, RIGHT, FORWARD, PICKUP, TOGGLE) + ((DROP,) if drops else ())

    def blocked_by_object(cell, objects) -> int:
        for index, where in enumerate(objects):
            if where == cell:
                return index
        return -1

    seen = {start}
    frontier = [start]
    depth = 0
    while frontier:
        depth += 1
        following = []
        for state in frontier:
            x, y, direction, held, objects, door_state = state
            ahead = _front(x, y, direction)
            for action in actions:
                won = False
                if action == LEFT:
                    successor = (x, y, (direction - 1) % 4, held, objects, door_state)
                elif action == RIGHT:
                    successor = (x, y, (direction + 1) % 4, held, objects, door_state)
                elif action == FORWARD:
                    if ahead in walls or blocked_by_object(ahead, objects) >= 0:
                        continue
                    index = door_index.get(ahead)
                    if index is not None and door_state[index] != 0:
                        continue
                    won = success == "goal" and ahead in goals
                    successor = (ahead[0], ahead[1], direction, held, objects, door_state)
                elif action == PICKUP:
                    index = blocked_by_object(ahead, objects)
                    if held != -1 or index < 0:
                        continue
                    moved = objects[:index] + (None,) + objects[index + 1:]
                    won = success == "pickup" and index == target_index
                    successor = (x, y, direction, index, moved, door_state)
                elif action == DROP:
                    if (held == -1 or ahead in walls or ahead in door_index or ahead in goals
                            or blocked_by_object(ahead, objects) >= 0):
                        continue
                    moved = objects[:held] + (ahead,) + objects[held + 1:]
                    successor = (x, y, direction, -1, moved, door_state)
                else:                                   # TOGGLE
                    index = door_index.get(ahead)
                    if index is not None:
                        now = door_state[index]
                        if now == 2:
                            if held == -1 or not is_key[held] or colours[held] != doors[index].color:
                                continue
                            changed = 0
                        else:
                            changed = 1 - now
                        won = success == "door" and index == locked_goal and changed == 0
                        successor = (x, y, direction, held, objects,
                                     door_state[:index] + (changed,) + door_state[index + 1:])
                    else:
                        box = blocked_by_object(ahead, objects)
                        if box < 0 or not is_box[box]:
                            continue
                        moved = objects[:box] + ((-1, -1),) + objects[box + 1:]
                        successor = (x, y, direction, held, moved, door_state)
                if won:
                    return depth
                if successor not in seen:
                    if len(seen) >= OPTIMUM_STATES:
                        return None
                    seen.add(successor)
                    following.append(successor)
        frontier = following
    return None
