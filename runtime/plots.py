"""Figures of runs and experiments, after the paper's (matplotlib, Agg backend: no display).

* `draw_arena` + a path: the robot's trajectory over the arena with the obstacles, the lamp
  and the recharge area (the paper's Figure 10);
* `draw_sequence`: the selected behavior over the selection count (Figures 8 and 9);
* `draw_activations`: the behaviors' activations and the battery over time (Figures 6, 7);
* `plot_run` puts these on one page for `bnc run --plot`; `plot_experiment` writes the
  experiment's figures (selections per trial, and Figures 6-10 for its first trial).

The paper numbers behaviors 1 recharge, 2 follow light, 3 avoid, 4 go straight (declaration
order of `examples/khepera.bn`); the sequence plots use the same numbering.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Sequence

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402  (after choosing the backend)
from matplotlib.patches import Circle, Rectangle  # noqa: E402

from bndsl.runtime.worlds.khepera_layouts import Box, Disc, Layout  # noqa: E402

CONDITION_COLOURS = {"network": "tab:red", "planning": "tab:blue"}


def draw_arena(ax, layout: Layout, *, reach: float | None = 800.0) -> None:
    """Walls, obstacles, the recharge area and the lamp (with the circle of ``reach`` mm
    inside which the program's `near_recharge_area` holds)."""
    size = layout.size
    ax.add_patch(Rectangle((0, 0), size, size, fill=False, linewidth=2.0, edgecolor="black"))
    for item in layout.obstacles:
        if isinstance(item, Box):
            ax.add_patch(Rectangle((item.x0, item.y0), item.x1 - item.x0, item.y1 - item.y0, color="dimgray"))
        elif isinstance(item, Disc):
            ax.add_patch(Circle((item.x, item.y), item.radius, color="dimgray"))
    x0, y0, x1, y1 = layout.area
    ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, color="gold", alpha=0.35, label="recharge area"))
    ax.plot(*layout.light, marker="*", markersize=16, color="orange", markeredgecolor="black",
            linestyle="none", label="light")
    if reach:
        ax.add_patch(Circle(layout.light, reach, fill=False, linestyle=":", edgecolor="orange"))
    ax.set_xlim(-10, size + 10)
    ax.set_ylim(-10, size + 10)
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")


def draw_path(ax, xs: Sequence[float], ys: Sequence[float], *, colour: str = "tab:blue", label: str | None = None) -> None:
    """A trajectory with its start (circle) and end (cross) marked."""
    if not xs:
        return
    ax.plot(xs, ys, color=colour, linewidth=1.0, label=label)
    ax.plot(xs[0], ys[0], marker="o", color=colour, markersize=7)
    ax.plot(xs[-1], ys[-1], marker="x", color=colour, markersize=9, markeredgewidth=2)


def draw_sequence(ax, behavior_names: Sequence[str], sequence: Sequence[int], *, colour: str = "tab:blue",
                  title: str | None = None) -> None:
    """Behavior number (1-based, declaration order) of every selection, as in Figures 8/9."""
    ax.step(range(1, len(sequence) + 1), [b + 1 for b in sequence], where="post", color=colour, linewidth=0.8)
    ax.set_yticks(range(1, len(behavior_names) + 1))
    ax.set_yticklabels([f"{i + 1} {name}" for i, name in enumerate(behavior_names)], fontsize=8)
    ax.set_ylim(0.5, len(behavior_names) + 0.5)
    ax.set_xlabel("behavior selections")
    if title:
        ax.set_title(title, fontsize=10)


def draw_activations(ax, behavior_names: Sequence[str], activations: Sequence[Sequence[float]],
                     battery: Sequence[float] | None = None) -> None:
    """Each behavior's activation per tick; the battery level on a second axis."""
    ticks = range(len(activations))
    for index, name in enumerate(behavior_names):
        ax.plot(ticks, [a[index] for a in activations], linewidth=0.8, label=name)
    ax.set_xlabel("tick")
    ax.set_ylabel("activation")
    ax.legend(fontsize=7, loc="upper left")
    if battery:
        other = ax.twinx()
        other.plot(range(len(battery)), battery, color="black", linestyle="--", linewidth=1.0)
        other.set_ylabel("battery (dashed)")


def plot_run(path: str | Path, network, world, record, activations: Sequence[Sequence[float]] | None = None) -> None:
    """One page for `bnc run --plot`: trajectory (Khepera worlds), behavior sequence and,
    when given, activations with the battery."""
    names = [b.name for b in network.behaviors]
    index = {name: i for i, name in enumerate(names)}
    sequence = [index[name] for name in record.sequence]
    history = getattr(world, "history", None)
    layout = getattr(getattr(world, "simulator", None), "layout", None)
    panels = 1 + (layout is not None and history is not None) + (activations is not None)
    figure = plt.figure(figsize=(6.5 * panels, 5.5))
    column = 1
    if layout is not None and history is not None:
        ax = figure.add_subplot(1, panels, column)
        draw_arena(ax, layout)
        draw_path(ax, history.x, history.y)
        ax.set_title(f"trajectory ({record.ticks} ticks)", fontsize=10)
        column += 1
    ax = figure.add_subplot(1, panels, column)
    draw_sequence(ax, names, sequence, title=f"{record.selections} selections, stop: {record.stop}")
    column += 1
    if activations is not None:
        ax = figure.add_subplot(1, panels, column)
        battery = list(history.battery) if history is not None and hasattr(history, "battery") else None
        draw_activations(ax, names, activations, battery)
        ax.set_title("activations and battery", fontsize=10)
    figure.tight_layout()
    figure.savefig(path, dpi=110)
    plt.close(figure)


def plot_experiment(result: Any, out: str | Path) -> list[Path]:
    """``selections.png`` (both conditions, trial by trial), and for the first trial
    ``trajectories.png`` (Figure 10), ``sequences.png`` (Figures 8 and 9) and
    ``activations.png`` (activations and battery, Figures 6 and 7)."""
    from bndsl.runtime.worlds.khepera_layouts import get_layout

    out = Path(out)
    written: list[Path] = []
    pairs = result.paired()
    if not pairs:
        return written
    figure, ax = plt.subplots(figsize=(7.5, 4.5))
    for number, (a, b) in enumerate(pairs):
        ax.plot([0, 1], [a["selections"], b["selections"]], color="lightgray", linewidth=0.8, zorder=1)
    for position, name in enumerate(("network", "planning")):
        values = [p[position]["selections"] for p in pairs]
        ax.scatter([position] * len(values), values, color=CONDITION_COLOURS[name], zorder=2, s=14)
        ax.boxplot(values, positions=[position + (0.25 if position else -0.25)], widths=0.15, showfliers=False)
    ax.set_xticks([0, 1])
    ax.set_xticklabels(["network alone", "with planning"])
    ax.set_xlim(-0.6, 1.6)
    ax.set_ylabel("selections to first recharge")
    stats = result.statistics
    ax.set_title(f"{stats['pairs']} paired trials: ratio of medians {stats['ratio_of_medians']['value']:.2f}, "
                 f"Wilcoxon p = {stats['wilcoxon']['p_value']:.2g}", fontsize=10)
    figure.tight_layout()
    written.append(_save(figure, out / "selections.png"))

    first_network, first_planning = pairs[0]
    layout = get_layout(result.config["world_options"].get("layout", "paper"))
    figure, axes = plt.subplots(1, 2, figsize=(12, 6))
    for ax, trial, title in ((axes[0], first_network, "(a) network alone"), (axes[1], first_planning, "(b) with planning")):
        draw_arena(ax, layout)
        xs = [p[0] for p in trial["path"]]
        ys = [p[1] for p in trial["path"]]
        draw_path(ax, xs, ys, colour=CONDITION_COLOURS[trial["condition"]])
        ax.set_title(f"{title}: {trial['selections']} selections", fontsize=10)
    figure.tight_layout()
    written.append(_save(figure, out / "trajectories.png"))

    names = list(first_network["behaviors"])
    figure, axes = plt.subplots(2, 1, figsize=(10, 6))
    for ax, trial, title in ((axes[0], first_network, "network alone (Figure 8)"),
                             (axes[1], first_planning, "with planning (Figure 9)")):
        draw_sequence(ax, names, trial["sequence"], colour=CONDITION_COLOURS[trial["condition"]],
                      title=f"{title}: {trial['selections']} selections")
    figure.tight_layout()
    written.append(_save(figure, out / "sequences.png"))

    if first_network.get("activations"):
        figure, axes = plt.subplots(2, 1, figsize=(10, 7))
        for ax, trial, title in ((axes[0], first_network, "network alone (Figure 6)"),
                                 (axes[1], first_planning, "with planning (Figure 7)")):
            draw_activations(ax, names, trial["activations"], trial.get("battery"))
            ax.set_title(title, fontsize=10)
        figure.tight_layout()
        written.append(_save(figure, out / "activations.png"))
    return written


def _save(figure, path: Path) -> Path:
    figure.savefig(path, dpi=110)
    plt.close(figure)
    return path
