"""`bnc plan -o TREE.svg|png|pdf`: the behavior search tree drawn like the paper's Figure 2.

Drawn with matplotlib's Agg canvas (no pyplot, no Graphviz): leaves are spaced evenly in
depth-first order, a parent sits above the middle of its children, one row per level.
Each node is a box with its behavior and the activation that put it in the tree (a leaf
also with why it stopped and its score); the chosen path is filled and its edges are
bold, and a legend says so.  The figure grows with the number of leaves and levels up to
a cap, past which the labels shrink rather than the picture growing without bound.
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable

PICTURE_SUFFIXES = (".svg", ".png", ".pdf")
MAX_INCHES = 40.0
CHOSEN_FILL = "#ffe9a8"


def draw_tree(path: str | Path, root, chosen: set[int], label: Callable[[object], str], title: str) -> None:
    """Draw the tree under ``root`` to ``path`` (format from the suffix); ``chosen`` holds
    the ids of the nodes on the chosen path, ``label`` gives a node's text."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    positions: dict[int, tuple[float, float]] = {}
    nodes: list = []
    leaves = 0
    depth = 0
    stack: list[tuple[object, bool]] = [(root, False)]
    while stack:                                   # post-order without recursion (depth <= 32)
        node, expanded = stack.pop()
        if not expanded and node.children:
            stack.append((node, True))
            stack.extend((child, False) for child in reversed(node.children))
            continue
        if node.children:
            xs = [positions[id(child)][0] for child in node.children]
            x = (min(xs) + max(xs)) / 2
        else:
            x = float(leaves)
            leaves += 1
        positions[id(node)] = (x, -float(node.depth))
        depth = max(depth, node.depth)
        nodes.append(node)
    width = min(MAX_INCHES, max(6.0, 2.3 * leaves))
    height = min(MAX_INCHES, max(3.0, 1.1 * (depth + 1) + 1.0))
    font = max(3.0, min(8.0, 8.0 * width / (2.3 * max(leaves, 1))))
    figure = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(figure)
    axes = figure.add_subplot()
    for node in nodes:
        x, y = positions[id(node)]
        for child in node.children:
            cx, cy = positions[id(child)]
            on_path = id(child) in chosen and id(node) in chosen
            axes.plot([x, cx], [y, cy], color="black" if on_path else "0.6", linewidth=2.5 if on_path else 0.8,
                      zorder=1)
    for node in nodes:
        x, y = positions[id(node)]
        style = dict(boxstyle="round,pad=0.3", facecolor=CHOSEN_FILL if id(node) in chosen else "white",
                     edgecolor="black" if id(node) in chosen else "0.5",
                     linewidth=1.5 if id(node) in chosen else 0.8)
        axes.text(x, y, label(node), ha="center", va="center", fontsize=font, bbox=style, zorder=2)
    axes.set_xlim(-0.7, max(leaves - 1, 0) + 0.7)
    axes.set_ylim(-depth - 0.6, 0.6)
    axes.set_yticks([-float(level) for level in range(depth + 1)], [f"level {level}" for level in range(depth + 1)])
    axes.set_xticks([])
    for side in ("top", "right", "bottom"):
        axes.spines[side].set_visible(False)
    axes.legend(handles=[Patch(facecolor=CHOSEN_FILL, edgecolor="black", label="chosen path"),
                         Line2D([], [], color="0.6", linewidth=0.8, label="other expansions")],
                loc="lower right", fontsize=7, framealpha=0.9)
    axes.set_title(title, fontsize=8)
    figure.savefig(path, dpi=110)
