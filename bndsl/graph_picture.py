"""The link graph drawn with matplotlib: `bnc graph --format svg|png` without Graphviz.

Nodes sit where `bndsl.graph_layout` puts them (sensors, behaviors, goals in layers,
wide layers wrapped); links are drawn in the styles of the DOT export and explained by a
legend.  The same drawing, given one tick of a trace, colours the behaviors by activation,
fills the true sensors and rings the selected behavior: `bnc view --frame` uses it.

One layout unit is one em at `FONT_POINTS`, so the picture's size follows
the network's and labels never shrink below a readable size; only a network wider than
`MAX_INCHES` is scaled down as a whole.
"""

from __future__ import annotations

from typing import Any, Mapping, Sequence

from bndsl.graph_layout import Layout, layered_layout, link_ends
from bndsl.linkgraph import EBN_LINK_MEANINGS

FONT_POINTS = 9.0
UNIT_INCHES = FONT_POINTS / 72.0     # one layout unit is one em of the labels' font
MAX_INCHES = 22.0

LINK_STYLES: dict[str, dict[str, Any]] = {
    "predecessor": {"color": "#1f4e79", "linestyle": "solid", "head": "-|>",
                    "label": "predecessor (solid): needs what the target adds"},
    "successor": {"color": "#1f4e79", "linestyle": "dashed", "head": "-|>",
                  "label": "successor (dashed): adds what the target needs"},
    "conflictor": {"color": "#c00000", "linestyle": "solid", "head": "-[",
                   "label": "conflictor (red, bar head): target deletes its precondition"},
    "sensor": {"color": "#777777", "linestyle": "dashed", "head": "-|>",
               "label": "sensor → behavior: a precondition"},
    "goal": {"color": "#2e7d32", "linestyle": "solid", "head": "-|>",
             "label": "goal → behavior: the behavior adds the goal"},
    "protected_goal": {"color": "#c00000", "linestyle": "dotted", "head": "-[",
                       "label": "protected goal (red, dotted): the behavior undoes it"},
}
NODE_STYLES = {
    "sensor": {"boxstyle": "round,pad=0.3,rounding_size=0.8", "face": "#f2f2f2", "edge": "#555555"},
    "behavior": {"boxstyle": "round,pad=0.3,rounding_size=0.3", "face": "#ffffff", "edge": "#1f4e79"},
    "goal": {"boxstyle": "sawtooth,pad=0.3,tooth_size=0.25", "face": "#e8f5e9", "edge": "#2e7d32"},
}


def figure_size(layout: Layout, legend_rows: int = 3) -> tuple[float, float, float]:
    """(width, height, scale) in inches for ``layout`` with a legend below it."""
    width = (layout.width + 4.0) * UNIT_INCHES
    height = (layout.height + 4.0) * UNIT_INCHES * 1.6 + 0.22 * legend_rows + 0.5
    scale = min(1.0, MAX_INCHES / width)
    return max(width * scale, 6.0), max(height * scale, 3.0), scale


def draw_graph(ax, graph: Mapping[str, Any], layout: Layout | None = None, *,
               activation: Mapping[str, float] | None = None, selected: str | None = None,
               true_sensors: Sequence[str] | None = None, scale: float = 1.0, legend: bool = True) -> None:
    """Draw ``graph`` (a `bnc graph --format json` dictionary) on ``ax``; with a tick's
    ``activation`` (behavior name -> value), ``selected`` and ``true_sensors`` shown."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import FancyArrowPatch

    layout = layout or layered_layout(graph)
    places = layout.by_id()
    fontsize = FONT_POINTS * scale
    peak = max([*(activation or {}).values(), 0.0]) or 1.0
    true = set(true_sensors or ())
    cmap = _activation_colours()
    boxes = {}
    for place in layout.places:
        style = NODE_STYLES[place.kind]
        face, edge, width = style["face"], style["edge"], 1.0
        if place.kind == "behavior" and activation is not None:
            face = cmap(min(1.0, activation.get(place.name, 0.0) / peak))
        if place.kind == "sensor" and true_sensors is not None and place.name in true:
            face = "#fff3b0"
        if place.kind == "behavior" and place.name == selected:
            edge, width = "#d62728", 3.0
        boxes[place.id] = ax.text(
            place.x, place.y, place.name, ha="center", va="center", fontsize=fontsize, zorder=3,
            bbox={"boxstyle": style["boxstyle"], "facecolor": face, "edgecolor": edge, "linewidth": width})
    for link in graph.get("links", []):
        source, target = link_ends(link)
        if source not in places or target not in places:
            continue
        style = LINK_STYLES[link["type"]]
        a, b = places[source], places[target]
        if link["type"] in ("sensor",):
            start, end = (a.x, a.y + a.height / 2), (b.x, b.y - b.height / 2)
            bend = 0.0
        elif link["type"] in ("goal", "protected_goal"):
            start, end = (a.x, a.y - a.height / 2), (b.x, b.y + b.height / 2)
            bend = 0.0
        else:
            start, end = (a.x, a.y), (b.x, b.y)
            # between behaviors: arcs, the two directions of a pair on opposite sides
            bend = 0.35 if link["type"] != "conflictor" else -0.25
        ax.add_patch(FancyArrowPatch(
            start, end, arrowstyle=style["head"] + (",head_length=4,head_width=2.5" if style["head"] == "-|>" else ",widthB=3"),
            connectionstyle=f"arc3,rad={bend}", color=style["color"], linestyle=style["linestyle"],
            linewidth=0.8, alpha=0.7, zorder=1, shrinkA=6 * scale, shrinkB=8 * scale, mutation_scale=scale * 1.5))
    ax.set_xlim(-2.0, layout.width + 2.0)
    ax.set_ylim(layout.height + 2.5, -2.5)
    ax.axis("off")
    if legend:
        present = {link["type"] for link in graph.get("links", [])}
        ebn = graph.get("params", {}).get("rule") == "ebn"     # Dorer's kinds (`bndsl.linkgraph`)
        handles = [Line2D([], [], color=LINK_STYLES[t]["color"], linestyle=LINK_STYLES[t]["linestyle"],
                          label=EBN_LINK_MEANINGS[t] if ebn else LINK_STYLES[t]["label"])
                   for t in LINK_STYLES if t in present]
        if activation is not None:
            from matplotlib.patches import Patch
            handles.append(Patch(facecolor=cmap(1.0), edgecolor="#1f4e79", label="behavior colour: activation (dark = high)"))
            handles.append(Patch(facecolor="white", edgecolor="#d62728", linewidth=2.5, label="selected behavior"))
            if true_sensors is not None:
                handles.append(Patch(facecolor="#fff3b0", edgecolor="#555555", label="true sensor"))
        if handles:
            ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, 0.0), ncol=2,
                      fontsize=max(6.0, fontsize * 0.85), frameon=False)


def _activation_colours():
    from matplotlib import colormaps
    from matplotlib.colors import LinearSegmentedColormap

    base = colormaps["Blues"]
    return LinearSegmentedColormap.from_list("activation", [base(0.05), base(0.75)])


def render_graph(graph: Mapping[str, Any], path: str, fmt: str) -> None:
    """Write the drawing of ``graph`` to ``path`` as ``fmt`` (svg or png)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    layout = layered_layout(graph)
    width, height, scale = figure_size(layout)
    figure = plt.figure(figsize=(width, height))
    ax = figure.add_axes((0.02, 0.2, 0.96, 0.72))
    draw_graph(ax, graph, layout, scale=scale)
    ax.set_title(f"behavior network {graph.get('network', '')}", fontsize=FONT_POINTS * scale * 1.2)
    save_figure(figure, path, fmt)


def save_figure(figure, path: str, fmt: str) -> None:
    """Save and close ``figure`` with no date, tool version or random ids in the file:
    the same drawing gives the same bytes."""
    import matplotlib
    import matplotlib.pyplot as plt

    metadata = {"Date": None, "Creator": None} if fmt == "svg" else {"Software": None}
    try:
        with matplotlib.rc_context({"svg.hashsalt": "bndsl"}):
            figure.savefig(path, format=fmt, dpi=100, metadata=metadata)
    finally:
        plt.close(figure)
