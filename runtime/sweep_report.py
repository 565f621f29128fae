"""What a sweep's results say: a ranked summary with bootstrap intervals, a table, a plot.

Ranking.  Settings are ranked by how many of their episodes achieved the goal (the stop
condition), then by the mean of the metric (fewer selections or ticks is better; with
``--metric achieved`` the achieved rate is the metric).  Achieved comes first because a
setting that is quick when it succeeds but often fails is not the better one, and the
mean selections of a failing episode only measure ``--max-ticks``.

Censoring.  An episode that never reached its goal is *censored* (`sweep_store.Row`): its
selections and ticks say when it was cut off, not how long the task takes.  Means of
selections and ticks are taken over the achieved episodes only; the censored ones are
counted apart (``censored`` in the summary) and marked in the table and the plot.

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
from bndsl.runtime.sweep_store import ResultStore, Row
from bndsl.runtime.sweep_values import Parameter, format_value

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
        measured = ok if metric == "achieved" else [r for r in ok if not r.censored]
        entry: dict[str, Any] = {
            "setting": dict(zip(names, setting)),
            "episodes": len(ok),
            "failed": len(rows) - len(ok),
            "achieved": sum(bool(r.achieved) for r in ok),
            "censored": sum(r.censored for r in ok),
            "metric": metric,
            "mean": None,
            "low": None,
            "high": None,
        }
        if measured:
            values = [metric_value(r, metric) for r in measured]
            rng = np.random.default_rng([definition.seed, index])
            entry["mean"] = float(np.mean(values))
            entry["low"], entry["high"] = bootstrap_interval(values, rng)
        entries.append((index, entry))

    def key(item: tuple[int, dict]) -> tuple:
        index, entry = item
        if not entry["episodes"]:
            return (1, 0.0, 0.0, index)
        rate = entry["achieved"] / entry["episodes"]
        if entry["mean"] is None:
            return (0, -rate, math.inf, index)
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
    censoring = metric != "achieved"
    mean_header = f"mean {metric}" + (" (achieved)" if censoring else "")
    header = ["rank", *names, "achieved", *(["censored"] if censoring else []), mean_header,
              f"{int(CONFIDENCE * 100)}% interval"]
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
        censored = [str(entry["censored"])] if censoring else []
        lines.append([str(entry["rank"]), *setting, achieved, *censored, mean, interval])
    widths = [max(len(row[i]) for row in [header, *lines]) for i in range(len(header))]
    text = ["  ".join(cell.rjust(w) for cell, w in zip(row, widths)) for row in [header, *lines]]
    order = "the achieved rate" if metric == "achieved" else f"episodes achieved, then mean {metric}"
    shown = f"best {min(top, len(summary))} of {len(summary)} settings" if len(summary) > top else \
        f"all {len(summary)} setting{'s' if len(summary) != 1 else ''}"
    note = ("\ncensored: episodes that never reached the goal; they count against `achieved` and are left "
            "out of the mean") if censoring and any(e["censored"] for e in summary) else ""
    return f"{shown}, ranked by {order} ({int(CONFIDENCE * 100)}% bootstrap interval):\n" + "\n".join(text) + note


def _number(value: float) -> str:
    return f"{value:.3g}" if abs(value) < 1000 else f"{value:.0f}"


def plot_summary(path: str | Path, summary: list[dict[str, Any]], parameters: Sequence[Parameter],
                 title: str) -> bool:
    """Draw the summary to ``path`` (format from the suffix); False when there is nothing
    to plot (no parameter swept, or no finished episode).  Settings with censored episodes
    are labelled with their count; a setting whose episodes were all censored has no mean
    and is labelled "all censored"."""
    if not parameters or all(entry["episodes"] == 0 for entry in summary):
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
    for x, value in zip(position, parameter.values):
        entry = by_value[value]
        censored = entry.get("censored", 0)
        if censored and entry["mean"] is not None:
            axes.annotate(f"{censored} censored", (x, entry["mean"]), textcoords="offset points", xytext=(4, 6),
                          fontsize=7, color="tab:red")
        elif entry["mean"] is None and entry["episodes"]:
            axes.axvline(x, color="tab:red", alpha=0.3, linestyle=":")
            axes.annotate("all censored", (x, 0.98), xycoords=("data", "axes fraction"), rotation=90,
                          ha="right", va="top", fontsize=7, color="tab:red")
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
    censored = np.zeros_like(grid_sum)
    episodes = np.zeros_like(grid_sum)
    row_of = {v: i for i, v in enumerate(rows.values)}
    column_of = {v: i for i, v in enumerate(columns.values)}
    for entry in summary:
        i, j = row_of[entry["setting"][rows.name]], column_of[entry["setting"][columns.name]]
        censored[i, j] += entry.get("censored", 0)
        episodes[i, j] += entry["episodes"]
        if entry["mean"] is None:
            continue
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
                text = _number(value) + (f"\n({censored[i, j]:.0f} cens.)" if censored[i, j] else "")
                axes.text(j, i, text, ha="center", va="center", fontsize=7, color="white" if dark else "black")
            elif episodes[i, j]:
                axes.text(j, i, "all\ncensored", ha="center", va="center", fontsize=7, color="tab:red")
