"""A MiniGrid game as a viewer's grid: the cells that never change, the objects, the agent.

The shape is the grid scene of spec/worlds.md (section 5), which `bnc view` and its frames
draw for any world: ``x`` counts columns from the left, ``y`` rows from the top, and the
agent's direction is MiniGrid's (0 faces +x, 1 +y, 2 -x, 3 -y).  Walls, the goal, lava and
floor tiles are the scene's ``cells``; doors, keys, balls and boxes are ``objects``, listed
again in every tick's state because they move or open.
"""

from __future__ import annotations

from typing import Any

FIXED = ("wall", "goal", "lava", "floor")
"""Cell types a MiniGrid task never changes."""


def grid_scene(game) -> dict[str, Any]:
    """The grid as the game was reset: fixed cells, and the objects and agent at the start."""
    cells = [{"x": x, "y": y, "type": cell.type, "color": cell.color}
             for x, y, cell in _cells(game) if cell.type in FIXED]
    return {"width": game.grid.width, "height": game.grid.height, "cells": cells,
            "objects": grid_objects(game), "agent": agent(game)}


def grid_objects(game) -> list[dict[str, Any]]:
    """Every object that can move or change, where it lies now (a carried one lies nowhere)."""
    objects = []
    for x, y, cell in _cells(game):
        if cell.type in FIXED:
            continue
        item: dict[str, Any] = {"x": x, "y": y, "type": cell.type, "color": cell.color}
        if cell.type == "door":
            item["state"] = "open" if cell.is_open else "locked" if cell.is_locked else "closed"
        objects.append(item)
    return objects


def agent(game) -> list[int]:
    """``[x, y, direction]``."""
    return [int(game.agent_pos[0]), int(game.agent_pos[1]), int(game.agent_dir)]


def _cells(game):
    width = game.grid.width
    for index, cell in enumerate(game.grid.grid):
        if cell is not None:
            yield index % width, index // width, cell
