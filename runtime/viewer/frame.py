"""One tick of a trace as a picture: the viewer's graph and world panels, by matplotlib.

`bnc view TRACE --frame N -o F.png|svg` draws what the page shows at tick N (the link
graph coloured by activation with the selected behavior ringed and the true sensors
filled; the Khepera arena with the trajectory so far, the robot, its heading and IR rays,
or the state propositions of a symbolic world) so a CI job can attach it to a report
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
    world_panel = scene is not None and scene.get("kind") in ("khepera", "symbolic") or "true" in record
    figure = plt.figure(figsize=(width + (6.0 if world_panel else 0.0), max(height, 6.5 if world_panel else 0)))
    share = width / (width + (6.0 if world_panel else 0.0))
    ax = figure.add_axes((0.01, 0.22, share - 0.02, 0.7))
    draw_graph(ax, graph, layout, activation=record["activation"], selected=record["selected"],
               true_sensors=record.get("true"), scale=scale)
    theta = record["theta"]
    ax.set_title(f"{graph.get('network', '')}: tick {record['tick']}, selected "
                 f"{record['selected'] or '(none)'}, θ = {theta:.4f}, {record['rounds']} rounds", fontsize=10)
    if world_panel:
        world_ax = figure.add_axes((share + 0.01, 0.1, 1.0 - share - 0.02, 0.8))
        if scene is not None and scene.get("kind") == "khepera":
            draw_khepera(world_ax, scene, ticks, index)
        else:
            draw_propositions(world_ax, record)
    save_figure(figure, path, fmt)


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


def draw_propositions(ax, record: Mapping[str, Any]) -> None:
    """A symbolic world's counts (or the true sensors) as a list."""
    counts = (record.get("world") or {}).get("counts")
    if counts is None:
        counts = {name: 1 for name in record.get("true", [])}
    lines = [f"{'■' if count > 0 else '□'} {name}" + (f" ×{count}" if count > 1 else "") for name, count in counts.items()]
    ax.text(0.02, 0.98, "state propositions\n\n" + ("\n".join(lines) or "(none)"), va="top", ha="left",
            fontsize=9, family="monospace", transform=ax.transAxes)
    ax.axis("off")
