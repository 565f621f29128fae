"""One tick of a trace as a picture: the viewer's graph and world panels, by matplotlib.

`bnc view TRACE --frame N -o F.png|svg` draws what the page shows at tick N (the link
graph coloured by activation with the selected behavior ringed and the true sensors
filled; the Khepera arena with the trajectory so far, the robot, its heading and IR rays,
a grid world's cells, objects and agent (MiniGrid), or the state propositions of a
symbolic world) so a CI job can attach it to a report
without a browser.
"""

from __future__ import annotations

import math
from typing import Any, Mapping

from bndsl.runtime.trace_read import LoadedTrace


def render_frame(trace: LoadedTrace, index: int, path: str, fmt: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from bndsl.graph_layout import layered_layout
    from bndsl.graph_picture import draw_graph, figure_size, save_figure

    header = trace.header
    ticks = trace.ticks()
    record = ticks[index]
    graph = header["network"]
    layout = layered_layout(graph)
    scene = header.get("scene") or None
    width, height, scale = figure_size(layout, legend_rows=5)
    grid = scene is not None and isinstance(scene.get("grid"), dict)
    world_panel = grid or scene is not None and scene.get("kind") in ("khepera", "symbolic") or "true" in record
    figure = plt.figure(figsize=(width + (6.0 if world_panel else 0.0), max(height, 6.5 if world_panel else 0)))
    share = width / (width + (6.0 if world_panel else 0.0))
    ax = figure.add_axes((0.01, 0.22, share - 0.02, 0.7))
    draw_graph(ax, graph, layout, activation=record["activation"], selected=record["selected"],
               true_sensors=record.get("true"), scale=scale)
    ax.set_title(frame_title(graph, record), fontsize=10)
    if world_panel:
        world_ax = figure.add_axes((share + 0.01, 0.1, 1.0 - share - 0.02, 0.8))
        if grid:
            draw_grid(world_ax, scene, ticks, index)
        elif scene is not None and scene.get("kind") == "khepera":
            draw_khepera(world_ax, scene, ticks, index)
        else:
            draw_propositions(world_ax, record)
    save_figure(figure, path, fmt)


def frame_title(graph: Mapping[str, Any], record: Mapping[str, Any]) -> str:
    """The graph panel's title: the tick, what ran (under rule ebn a concurrent running set
    joined by ``+``, selected first), θ and the rounds."""
    running = record.get("running")
    ran = f"running {' + '.join(running)}" if running and len(running) > 1 else \
        f"selected {record['selected'] or '(none)'}"
    return (f"{graph.get('network', '')}: tick {record['tick']}, {ran}, θ = {record['theta']:.4f}, "
            f"{record['rounds']} round{'' if record['rounds'] == 1 else 's'}")


def draw_khepera(ax, scene: Mapping[str, Any], ticks: list[dict[str, Any]], index: int) -> None:
    from matplotlib.patches import Circle, Rectangle

    size = scene["size"]
    ax.add_patch(Rectangle((0, 0), size, size, fill=False, linewidth=2.0, edgecolor="black"))
    for item in scene["obstacles"]:
        if item["shape"] == "box":
            ax.add_patch(Rectangle((item["x0"], item["y0"]), item["x1"] - item["x0"], item["y1"] - item["y0"],
                                   color="dimgray", label="_obstacle"))
        else:
            ax.add_patch(Circle((item["x"], item["y"]), item["r"], color="dimgray"))
    x0, y0, x1, y1 = scene["area"]
    ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, color="gold", alpha=0.35, label="recharge area"))
    ax.plot(*scene["light"], marker="*", markersize=14, color="orange", markeredgecolor="black",
            linestyle="none", label="light")
    if scene.get("near_light"):
        ax.add_patch(Circle(scene["light"], scene["near_light"], fill=False, linestyle=":", edgecolor="orange",
                            label=f"light_dist < {scene['near_light']:g} mm"))
    xs = [t["world"]["x"] for t in ticks[:index + 1] if "world" in t]
    ys = [t["world"]["y"] for t in ticks[:index + 1] if "world" in t]
    ax.plot(xs, ys, color="tab:blue", linewidth=0.8, label="trajectory so far")
    state = ticks[index].get("world")
    if state is not None:
        heading, radius = state["heading"], scene["robot_radius"]
        c, s = math.cos(heading), math.sin(heading)
        for n, (mx, my, fx, fy) in enumerate(scene["ir_sensors"]):
            px, py = state["x"] + c * mx - s * my, state["y"] + s * mx + c * my
            dx, dy = c * fx - s * fy, s * fx + c * fy
            reading = min(max(state["ir"][n], 0.0), scene["ir_max"])
            length = scene["ir_range"] * math.sqrt(1.0 - reading / scene["ir_max"]) if reading > 0 else scene["ir_range"]
            ax.plot([px, px + dx * length], [py, py + dy * length], color="tab:red", linewidth=1.0,
                    alpha=1.0 if reading > 0 else 0.3, label="IR rays" if n == 0 else None)
        ax.add_patch(Circle((state["x"], state["y"]), radius, facecolor="lightsteelblue", edgecolor="black"))
        ax.plot([state["x"], state["x"] + c * radius * 1.6], [state["y"], state["y"] + s * radius * 1.6],
                color="black", linewidth=2)
        ax.set_title(f"x {state['x']:.1f}  y {state['y']:.1f}  heading {math.degrees(heading):.1f}°  "
                     f"battery {state['battery']:.1f}", fontsize=9)
    ax.set_xlim(-10, size + 10)
    ax.set_ylim(-10, size + 10)
    ax.set_aspect("equal")
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.04), ncol=3, frameon=False)
    ax.set_xticks([])
    ax.set_yticks([])


HEADINGS = ("east", "south", "west", "north")


def draw_grid(ax, scene: Mapping[str, Any], ticks: list[dict[str, Any]], index: int) -> None:
    """A grid world (spec/worlds.md: a scene's ``grid``) at tick ``index``: fixed cells,
    the objects, the agent's cells so far and the agent, facing its way; rows grow down."""
    from matplotlib.patches import Circle, Polygon, Rectangle

    grid = scene["grid"]
    width, height = grid["width"], grid["height"]
    state = ticks[index].get("world") or {}
    for cell in grid["cells"]:
        colour = {"wall": "dimgray", "lava": "darkorange"}.get(cell["type"], cell.get("color") or "gray")
        ax.add_patch(Rectangle((cell["x"], cell["y"]), 1, 1, color=colour,
                               alpha=0.35 if cell["type"] == "floor" else 1.0))
        if cell["type"] == "goal":
            ax.text(cell["x"] + 0.5, cell["y"] + 0.5, "G", color="white", ha="center", va="center", fontsize=9)
    for item in state.get("objects", grid.get("objects", [])):
        x, y, colour = item["x"], item["y"], item.get("color") or "gray"
        if item["type"] == "door":
            door_state = item.get("state")
            if door_state == "locked":
                ax.add_patch(Rectangle((x + 0.03, y + 0.03), 0.94, 0.94, color=colour))
            elif door_state == "closed":
                ax.add_patch(Rectangle((x + 0.06, y + 0.06), 0.88, 0.88, fill=False, edgecolor=colour, linewidth=2))
            else:
                ax.add_patch(Rectangle((x + 0.03, y + 0.03), 0.94, 0.15, fill=False, edgecolor=colour, linewidth=2))
        elif item["type"] == "key":
            ax.add_patch(Circle((x + 0.5, y + 0.32), 0.16, fill=False, edgecolor=colour, linewidth=2))
            ax.add_patch(Rectangle((x + 0.45, y + 0.45), 0.1, 0.4, color=colour))
        elif item["type"] == "ball":
            ax.add_patch(Circle((x + 0.5, y + 0.5), 0.32, color=colour))
        else:
            ax.add_patch(Rectangle((x + 0.15, y + 0.15), 0.7, 0.7, fill=False, edgecolor=colour, linewidth=2))
            ax.text(x + 0.5, y + 0.5, item["type"], ha="center", va="center", fontsize=6)
    path = [grid["agent"]] if grid.get("agent") else []
    path += [t["world"]["agent"] for t in ticks[:index + 1] if "agent" in (t.get("world") or {})]
    if path:
        ax.plot([p[0] + 0.5 for p in path], [p[1] + 0.5 for p in path], color="tab:red", linestyle=":",
                linewidth=1.2, label="the agent's cells so far (one point per tick)")
    agent = state.get("agent") or grid.get("agent")
    if agent is not None:
        x, y, direction = agent
        dx, dy = ((1, 0), (0, 1), (-1, 0), (0, -1))[direction % 4]
        cx, cy, r = x + 0.5, y + 0.5, 0.38
        tip = (cx + dx * r, cy + dy * r)
        left = (cx - dx * r * 0.8 - dy * r * 0.75, cy - dy * r * 0.8 + dx * r * 0.75)
        right = (cx - dx * r * 0.8 + dy * r * 0.75, cy - dy * r * 0.8 - dx * r * 0.75)
        ax.add_patch(Polygon([tip, left, right], closed=True, facecolor="tab:red", edgecolor="black",
                             label="agent, facing"))
        carrying = state.get("carrying")
        ax.set_title(f"agent x {x}, y {y}, facing {HEADINGS[direction % 4]}; carrying {carrying or 'nothing'}",
                     fontsize=9)
    ax.set_xlim(0, width)
    ax.set_ylim(height, 0)
    ax.set_aspect("equal")
    ax.set_xticks(range(width + 1), minor=True)
    ax.set_yticks(range(height + 1), minor=True)
    ax.set_axisbelow(True)
    ax.grid(which="minor", color="#e2e2e2", linewidth=0.6)
    ax.tick_params(which="both", length=0, labelbottom=False, labelleft=False)
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.02), ncol=2, frameon=False)


def draw_propositions(ax, record: Mapping[str, Any]) -> None:
    """A symbolic world's counts (or the true sensors) as a list."""
    counts = (record.get("world") or {}).get("counts")
    if counts is None:
        counts = {name: 1 for name in record.get("true", [])}
    lines = [f"{'■' if count > 0 else '□'} {name}" + (f" ×{count}" if count > 1 else "") for name, count in counts.items()]
    ax.text(0.02, 0.98, "state propositions\n\n" + ("\n".join(lines) or "(none)"), va="top", ha="left",
            fontsize=9, family="monospace", transform=ax.transAxes)
    ax.axis("off")
