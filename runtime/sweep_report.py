"""What a sweep's results say: a ranked summary with bootstrap intervals, a table, a plot.

Ranking.  Settings are ranked by how many of their episodes achieved the goal (the stop
condition), then by the mean of the metric (fewer selections or ticks is better; with
``--metric achieved`` the achieved rate is the metric).  Achieved comes first because a
setting that is quick when it succeeds but often fails is not the better one, and the
mean selections of a failing episode only measure ``--max-ticks``.

Intervals.  The interval of a mean is a 95% percentile bootstrap (2000 resamples of the
setting's episodes).  Its generator is seeded from the sweep's seed and the setting's
position, so the summary, like the results, is the same on every run of the same sweep.

The plot uses matplotlib's Agg canvas directly (no pyplot, no global backend): a heat map
of the mean for two parameters (the first on the vertical axis), a line with its
intervals for one, and for more than two a heat map of the first two averaged over the
others (the title says so).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from bndsl.runtime.statistics import bootstrap, rows_mean
from bndsl.runtime.sweep import Parameter, ResultStore, Row, format_value

BOOTSTRAP_RESAMPLES = 2000
CONFIDENCE = 0.95


def metric_value(row: Row, metric: str) -> float:
    if metric == "achieved":
        return 1.0 if row.achieved else 0.0
    return float(getattr(row, metric))


def bootstrap_interval(values: Sequence[float], rng: np.random.Generator) -> tuple[float, float]:
    """The percentile bootstrap interval of the mean of ``values`` (a point for one value)."""
    return bootstrap(rows_mean, values, rng=rng, resamples=BOOTSTRAP_RESAMPLES, confidence=CONFIDENCE)


def summarize(store: ResultStore) -> list[dict[str, Any]]:
    """One entry per setting, best first (see the module docstring), JSON-ready."""
    definition = store.definition
    metric = definition.metric
    names = [p.name for p in definition.parameters]
    by_setting: dict[int, list[Row]] = {}
    for row in store.ordered_rows():
        by_setting.setdefault(row.setting_index, []).append(row)
    entries = []
    for index, setting in enumerate(store.settings):
        rows = by_setting.get(index, [])
        ok = [r for r in rows if r.ok]
        entry: dict[str, Any] = {
            "setting": dict(zip(names, setting)),
            "episodes": len(ok),
            "failed": len(rows) - len(ok),
            "achieved": sum(bool(r.achieved) for r in ok),
            "metric": metric,
            "mean": None,
            "low": None,
            "high": None,
        }
        if ok:
            values = [metric_value(r, metric) for r in ok]
            rng = np.random.default_rng([definition.seed, index])
            entry["mean"] = float(np.mean(values))
            entry["low"], entry["high"] = bootstrap_interval(values, rng)
        entries.append((index, entry))

    def key(item: tuple[int, dict]) -> tuple:
        index, entry = item
        if not entry["episodes"]:
            return (1, 0.0, 0.0, index)
        rate = entry["achieved"] / entry["episodes"]
        mean = -entry["mean"] if metric == "achieved" else entry["mean"]
        return (0, -rate, mean, index)

    ranked = [entry for _, entry in sorted(entries, key=key)]
    for rank, entry in enumerate(ranked, 1):
        entry["rank"] = rank
    return ranked


def format_table(summary: list[dict[str, Any]], parameters: Sequence[Parameter], top: int = 5) -> str:
    """The best ``top`` settings as an aligned text table, with a header saying how ranked."""
    if not summary:
        return "no settings"
    metric = summary[0]["metric"]
    names = [p.name for p in parameters]
    header = ["rank", *names, "achieved", f"mean {metric}", f"{int(CONFIDENCE * 100)}% interval"]
    lines = []
    for entry in summary[:top]:
        setting = [format_value(entry["setting"][n]) for n in names]
        achieved = f"{entry['achieved']}/{entry['episodes']}"
        if entry["failed"]:
            achieved += f" ({entry['failed']} failed)"
        if entry["mean"] is None:
            mean, interval = "-", "-"
        else:
            mean = _number(entry["mean"])
            interval = f"[{_number(entry['low'])}, {_number(entry['high'])}]"
        lines.append([str(entry["rank"]), *setting, achieved, mean, interval])
    widths = [max(len(row[i]) for row in [header, *lines]) for i in range(len(header))]
    text = ["  ".join(cell.rjust(w) for cell, w in zip(row, widths)) for row in [header, *lines]]
    order = "the achieved rate" if metric == "achieved" else f"episodes achieved, then mean {metric}"
    shown = f"best {min(top, len(summary))} of {len(summary)} settings" if len(summary) > top else \
        f"all {len(summary)} setting{'s' if len(summary) != 1 else ''}"
    return f"{shown}, ranked by {order} ({int(CONFIDENCE * 100)}% bootstrap interval):\n" + "\n".join(text)


def _number(value: float) -> str:
    return f"{value:.3g}" if abs(value) < 1000 else f"{value:.0f}"


def plot_summary(path: str | Path, summary: list[dict[str, Any]], parameters: Sequence[Parameter],
                 title: str) -> bool:
    """Draw the summary to ``path`` (format from the suffix); False when there is nothing
    to plot (no parameter swept, or no finished episode)."""
    if not parameters or all(entry["mean"] is None for entry in summary):
        return False
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    figure = Figure(figsize=(6.4, 4.8), layout="constrained")
    FigureCanvasAgg(figure)
    axes = figure.add_subplot()
    metric = summary[0]["metric"]
    label = "achieved rate" if metric == "achieved" else f"mean {metric}"
    if len(parameters) == 1:
        _line(axes, summary, parameters[0], label)
    else:
        averaged = [p.name for p in parameters[2:]]
        _heat_map(figure, axes, summary, parameters[0], parameters[1], label)
        if averaged:
            title += f" (averaged over {', '.join(averaged)})"
    axes.set_title(title, fontsize=10)
    figure.savefig(path, dpi=100)
    return True


def _positions(parameter: Parameter) -> tuple[list[float], list[str] | None]:
    """x positions: the values themselves when numeric, else 0, 1, 2 ... with labels."""
    if parameter.spec.kind in ("number", "integer"):
        return [float(v) for v in parameter.values], None
    return list(range(len(parameter.values))), [format_value(v) for v in parameter.values]


def _line(axes, summary, parameter: Parameter, label: str) -> None:
    position, labels = _positions(parameter)
    by_value = {entry["setting"][parameter.name]: entry for entry in summary}
    points = [(x, by_value[v]) for x, v in zip(position, parameter.values) if by_value[v]["mean"] is not None]
    xs = [x for x, _ in points]
    means = np.array([e["mean"] for _, e in points])
    low = means - np.array([e["low"] for _, e in points])
    high = np.array([e["high"] for _, e in points]) - means
    axes.errorbar(xs, means, yerr=[low, high], marker="o", capsize=4, label=f"{label}, 95% interval")
    if labels is None and len(xs) > 1:
        axes.fill_between(xs, means - low, means + high, alpha=0.15)
    if labels is not None:
        axes.set_xticks(position, labels)
    axes.set_xlabel(parameter.name)
    axes.set_ylabel(label)
    axes.grid(alpha=0.3)
    axes.legend(fontsize=8)


def _heat_map(figure, axes, summary, rows: Parameter, columns: Parameter, label: str) -> None:
    grid_sum = np.zeros((len(rows.values), len(columns.values)))
    grid_count = np.zeros_like(grid_sum)
    row_of = {v: i for i, v in enumerate(rows.values)}
    column_of = {v: i for i, v in enumerate(columns.values)}
    for entry in summary:
        if entry["mean"] is None:
            continue
        i, j = row_of[entry["setting"][rows.name]], column_of[entry["setting"][columns.name]]
        grid_sum[i, j] += entry["mean"]
        grid_count[i, j] += 1
    with np.errstate(invalid="ignore"):
        grid = np.where(grid_count > 0, grid_sum / np.maximum(grid_count, 1), math.nan)
    image = axes.imshow(grid, origin="lower", aspect="auto", cmap="viridis_r" if "achieved" not in label else "viridis")
    figure.colorbar(image, ax=axes, label=label)
    axes.set_xticks(range(len(columns.values)), [format_value(v) for v in columns.values])
    axes.set_yticks(range(len(rows.values)), [format_value(v) for v in rows.values])
    axes.set_xlabel(columns.name)
    axes.set_ylabel(rows.name)
    if grid.size <= 400:
        finite = grid[np.isfinite(grid)]
        middle = (finite.min() + finite.max()) / 2 if finite.size else 0.0
        for (i, j), value in np.ndenumerate(grid):
            if np.isfinite(value):
                dark = value > middle if "achieved" not in label else value < middle
                axes.text(j, i, _number(value), ha="center", va="center", fontsize=7,
                          color="white" if dark else "black")
