"""Figures of runs and experiments for any world (matplotlib, Agg backend: no display).

Every run gets the behavior sequence (the paper's Figures 8 and 9) and the activations per
tick (Figures 6 and 7).  The world's own panel comes from its hooks: a world with
``draw(ax)`` draws itself and the run so far (the Khepera arena with the robot's path, the
paper's Figure 10); a world with ``render()`` (an RGB array, such as MiniGrid's frames)
is shown as a strip of frames at the run's key ticks: the first, each tick where a new
behavior starts (up to `MAX_FRAMES`), and the last.  A world's ``series()`` (name -> one
value per tick, e.g. Khepera's battery) is drawn on a second axis of the activations.

`draw_arena` and `draw_path` are the Khepera pictures; the sequence plots number behaviors
from 1 in declaration order, as the paper does.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Sequence

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402  (after choosing the backend)
import numpy as np  # noqa: E402
from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Circle, Rectangle  # noqa: E402
from matplotlib.ticker import MaxNLocator  # noqa: E402

CONDITION_COLOURS = {"network": "tab:red", "planning": "tab:blue"}
MAX_FRAMES = 6


def draw_arena(ax, layout, *, reach: float | None = 800.0) -> None:
    """Walls, obstacles, the recharge area and the lamp of a Khepera layout, with the
    circle of ``reach`` mm (dotted) inside which the program's `near_recharge_area` holds."""
    from bndsl.runtime.worlds.khepera_layouts import Box, Disc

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
        ax.add_patch(Circle(layout.light, reach, fill=False, linestyle=":", edgecolor="orange",
                            label=f"light_dist < {reach:g} mm (near_recharge_area)"))
    ax.set_xlim(-10, size + 10)
    ax.set_ylim(-10, size + 10)
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")


def draw_path(ax, xs: Sequence[float], ys: Sequence[float], *, colour: str = "tab:blue", label: str | None = None) -> None:
    """A trajectory with its start (circle) and end (cross) marked."""
    if not xs:
        return
    ax.plot(xs, ys, color=colour, linewidth=1.0, label=label or "trajectory")
    ax.plot(xs[0], ys[0], marker="o", color=colour, markersize=7, linestyle="none", label="start")
    ax.plot(xs[-1], ys[-1], marker="x", color=colour, markersize=9, markeredgewidth=2, linestyle="none", label="end")
    ax.legend(fontsize=7, loc="lower left", framealpha=0.85)


def draw_sequence(ax, behavior_names: Sequence[str], sequence: Sequence[int], *, colour: str = "tab:blue",
                  title: str | None = None) -> None:
    """Behavior number (1-based, declaration order) of every selection, as in Figures 8/9:
    selection i holds from i to i + 1, so the last one is a step like the others."""
    if sequence:
        levels = [b + 1 for b in sequence]
        ax.step(range(1, len(levels) + 2), levels + levels[-1:], where="post", color=colour, linewidth=0.8)
        ax.set_xlim(1, len(levels) + 1)
    ax.set_yticks(range(1, len(behavior_names) + 1))
    ax.set_yticklabels([f"{i + 1} {name}" for i, name in enumerate(behavior_names)], fontsize=8)
    ax.set_ylim(0.5, len(behavior_names) + 0.5)
    ax.set_xlabel("behavior selections")
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    if title:
        ax.set_title(title, fontsize=10)


def draw_activations(ax, behavior_names: Sequence[str], activations: Sequence[Sequence[float]],
                     series: dict[str, Sequence[float]] | None = None) -> str:
    """Each behavior's activation per tick (ticks numbered from 1, as in traces), the
    world's ``series`` dashed on a second axis; the legend sits outside the lines.
    Returns the panel's title."""
    ticks = range(1, len(activations) + 1)
    for index, name in enumerate(behavior_names):
        ax.plot(ticks, [a[index] for a in activations], linewidth=0.8, label=name)
    ax.set_xlabel("tick")
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_ylabel("activation")
    if activations:
        ax.set_xlim(1, max(2, len(activations)))
    handles, labels = ax.get_legend_handles_labels()
    drawn = [name for name, values in (series or {}).items() if values]
    if drawn:
        other = ax.twinx()
        for name, style in zip(drawn, ("--", ":", "-.")):
            values = series[name]
            line, = other.plot(range(1, len(values) + 1), values, color="black", linestyle=style, linewidth=1.0)
            handles.append(line)
            labels.append(name)
        other.set_ylabel(", ".join(drawn))
    ax.legend(handles, labels, fontsize=7, loc="upper left", bbox_to_anchor=(1.02 + 0.12 * bool(drawn), 1.0),
              borderaxespad=0.0)
    return "activations" + (" and " + ", ".join(drawn) if drawn else "")


class RunPictures:
    """Collects what the figures of one run need while it runs: the activations of every
    tick, and (for a world that renders) frames at the key ticks."""

    def __init__(self, network, world):
        self.names = [b.name for b in network.behaviors]
        self.world = world
        self.activations: list[np.ndarray] = []
        self.frames: list[tuple[str, Any]] = []
        self._renders = not world.can_draw() and callable(getattr(world.world, "render", None))
        self._last: int | None = None
        self._changes = 0

    def tick(self, result) -> None:
        """The run loop's ``on_tick``: called after the tick's selection, before it acts."""
        self.activations.append(result.activation.copy())
        if not self._renders or result.selected is None or result.selected == self._last:
            return
        first = self._last is None
        self._last = result.selected
        if first or self._changes < MAX_FRAMES - 2:
            self._changes += not first
            frame = self.world.render()
            if frame is not None:
                self.frames.append((f"tick {result.tick}: {self.names[result.selected]}", np.asarray(frame)))

    def series(self) -> dict[str, list[float]]:
        return {name: list(values) for name, values in self.world.series().items()}

    def finish(self, record) -> list[tuple[str, Any]]:
        """The run's pictures as (caption, RGB array): the world's drawing, or its frames
        with the final one."""
        if self.world.can_draw():
            figure = Figure(figsize=(6, 6))
            ax = figure.add_subplot(1, 1, 1)
            self.world.draw(ax)
            ax.set_title(f"{record.ticks} ticks, {record.selections} selections, stop: {record.stop}", fontsize=10)
            figure.tight_layout()
            canvas = FigureCanvasAgg(figure)
            canvas.draw()
            return [("world", np.asarray(canvas.buffer_rgba())[:, :, :3].copy())]
        if self._renders:
            frame = self.world.render()
            if frame is not None:
                return [*self.frames, (f"end, tick {record.ticks}: {record.stop}", np.asarray(frame))]
        return list(self.frames)


def _frame_strip(figure, grid, frames: Sequence[tuple[str, Any]]) -> None:
    """Frames side by side in one cell of ``grid``."""
    inner = grid.subgridspec(1, len(frames), wspace=0.05)
    for index, (caption, frame) in enumerate(frames):
        ax = figure.add_subplot(inner[0, index])
        ax.imshow(frame)
        ax.set_title(caption, fontsize=7)
        ax.axis("off")


def plot_run(path: str | Path, network, world, record, pictures: RunPictures | None = None,
             activations: Sequence[Sequence[float]] | None = None) -> None:
    """One page for `bnc run --plot`: the world's panel (drawn, or key frames), the
    behavior sequence and the activations with the world's series."""
    from bndsl.runtime.worlds import BoundWorld

    if not isinstance(world, BoundWorld):
        world = BoundWorld(world, network, type(world).__name__)
    names = [b.name for b in network.behaviors]
    index = {name: i for i, name in enumerate(names)}
    sequence = [index[name] for name in record.sequence]
    if activations is None and pictures is not None:
        activations = pictures.activations
    frames = pictures.finish(record) if pictures is not None and not world.can_draw() else []
    drawn = world.can_draw()
    columns = 1 + drawn + (activations is not None)
    rows = 2 if frames else 1
    figure = plt.figure(figsize=(6.5 * columns + 1.5, 5.5 + 3.0 * (rows - 1)))
    grid = figure.add_gridspec(rows, columns, height_ratios=[5.5, 3.0][:rows])
    column = 0
    if drawn:
        ax = figure.add_subplot(grid[0, column])
        world.draw(ax)
        ax.set_title(f"{record.ticks} ticks", fontsize=10)
        column += 1
    ax = figure.add_subplot(grid[0, column])
    draw_sequence(ax, names, sequence, title=f"{record.selections} selections, stop: {record.stop}")
    column += 1
    if activations is not None:
        ax = figure.add_subplot(grid[0, column])
        series = pictures.series() if pictures is not None else {}
        ax.set_title(draw_activations(ax, names, activations, series), fontsize=10)
    if frames:
        _frame_strip(figure, grid[1, :], frames)
    figure.tight_layout()
    figure.savefig(path, dpi=110)
    plt.close(figure)


def plot_experiment(result: Any, out: str | Path) -> list[Path]:
    """``selections.png`` (both conditions, trial by trial, censored trials hollow), and for
    the first trial ``trajectories.png`` (a world that draws itself; Figure 10) or
    ``frames.png`` (one that renders), ``sequences.png`` (Figures 8 and 9) and
    ``activations.png`` (Figures 6 and 7)."""
    out = Path(out)
    written: list[Path] = []
    pairs = result.paired()
    if not pairs:
        return written
    figure, ax = plt.subplots(figsize=(7.5, 4.5))
    for a, b in pairs:
        ax.plot([0, 1], [a["selections"], b["selections"]], color="lightgray", linewidth=0.8, zorder=1)
    for position, name in enumerate(("network", "planning")):
        trials = [p[position] for p in pairs]
        colour = CONDITION_COLOURS[name]
        done = [t["selections"] for t in trials if t["achieved"]]
        censored = [t["selections"] for t in trials if not t["achieved"]]
        ax.scatter([position] * len(done), done, color=colour, zorder=2, s=14)
        ax.scatter([position] * len(censored), censored, facecolors="white", edgecolors=colour, zorder=2, s=22)
        ax.boxplot([t["selections"] for t in trials], positions=[position + (0.25 if position else -0.25)],
                   widths=0.15, showfliers=False)
    ax.set_xticks([0, 1])
    ax.set_xticklabels(["network alone", "with planning"])
    ax.set_xlim(-0.6, 1.6)
    until = result.config.get("until")
    ax.set_ylabel(f"selections until {until}" if until else "selections until the goals hold")
    ax.legend(handles=[Line2D([], [], marker="o", linestyle="none", color="gray", label="achieved"),
                       Line2D([], [], marker="o", linestyle="none", markerfacecolor="white", color="gray",
                              label=f"censored (not achieved in {result.config['max_ticks']} ticks)")],
              fontsize=7, loc="upper right")
    stats = result.statistics
    ax.set_title(f"{stats['pairs']} paired trials: ratio of medians {stats['ratio_of_medians']['value']:.2f}, "
                 f"Wilcoxon p = {stats['wilcoxon']['p_value']:.2g}", fontsize=10)
    figure.tight_layout()
    written.append(_save(figure, out / "selections.png"))

    first = pairs[0]
    titles = ("(a) network alone", "(b) with planning")
    if first[0].get("pictures"):
        drawn = len(first[0]["pictures"]) == 1 and first[0]["pictures"][0][0] == "world"
        if drawn:
            figure, axes = plt.subplots(1, 2, figsize=(12, 6))
            for ax, trial, title in zip(axes, first, titles):
                ax.imshow(trial["pictures"][0][1])
                ax.set_title(f"{title}: {trial['selections']} selections", fontsize=10)
                ax.axis("off")
            figure.tight_layout()
            written.append(_save(figure, out / "trajectories.png"))
        else:
            width = max(len(first[0]["pictures"]), len(first[1]["pictures"]))
            figure = plt.figure(figsize=(2.6 * width, 6.0))
            grid = figure.add_gridspec(2, 1)
            for row, (trial, title) in enumerate(zip(first, titles)):
                _frame_strip(figure, grid[row, 0], trial["pictures"])
                figure.text(0.01, 0.98 - 0.5 * row, f"{title}: {trial['selections']} selections", fontsize=9,
                            va="top")
            written.append(_save(figure, out / "frames.png"))

    names = list(first[0]["behaviors"])
    figure, axes = plt.subplots(2, 1, figsize=(10, 6))
    for ax, trial, title in ((axes[0], first[0], "network alone (Figure 8)"),
                             (axes[1], first[1], "with planning (Figure 9)")):
        draw_sequence(ax, names, trial["sequence"], colour=CONDITION_COLOURS[trial["condition"]],
                      title=f"{title}: {trial['selections']} selections")
    figure.tight_layout()
    written.append(_save(figure, out / "sequences.png"))

    if first[0].get("activations"):
        figure, axes = plt.subplots(2, 1, figsize=(11, 7))
        for ax, trial, title in ((axes[0], first[0], "network alone (Figure 6)"),
                                 (axes[1], first[1], "with planning (Figure 7)")):
            panel = draw_activations(ax, names, trial["activations"], trial.get("series"))
            ax.set_title(f"{title}: {panel}", fontsize=10)
        figure.tight_layout()
        written.append(_save(figure, out / "activations.png"))
    return written


def _save(figure, path: Path) -> Path:
    figure.savefig(path, dpi=110)
    plt.close(figure)
    return path
