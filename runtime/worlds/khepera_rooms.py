"""The paper's comparison on many rooms: one experiment per layout, one table, one figure.

`bnc experiment FILE --world khepera --layouts paper,cluttered,random:1,... --out DIR` runs
the paired experiment (`runtime.experiment`) once per layout, each into its own directory
``DIR/LAYOUT`` (``:`` spelled ``-``), and then summarizes them: per layout the recharge rate
of both conditions, stuck and censored trials, the medians, the ratio of medians with its
bootstrap interval and the Wilcoxon p-value, as a table (``DIR/layouts.csv``, also printed)
and a figure (``DIR/layouts.png``: the ratio per layout with its 95% interval, beside the
paper's 1.88).  The rows are read back from each ``results.json``, so a summary can also be
made from experiments run one at a time (`summarize_directories`).
"""

from __future__ import annotations

import csv
import json
from pathlib import Path
from typing import Any, Sequence

PAPER_RATIO = 2586 / 1376
FIELDS = ("layout", "density", "trials", "network_recharged", "planning_recharged", "stuck", "censored",
          "network_median", "planning_median", "ratio", "ratio_low", "ratio_high", "wilcoxon_p")


def directory_name(layout: str) -> str:
    """A layout's sub-directory (``random:3`` -> ``random-3``)."""
    return layout.replace(":", "-")


def options_for(options: dict[str, str], layout: str) -> dict[str, str]:
    """The world options of one layout of a ``--layouts`` list: ``layout`` set, and
    ``density`` kept only for the random layouts (it means nothing to the named ones)."""
    kept = {key: value for key, value in options.items() if key != "density" or layout.startswith("random:")}
    return {**kept, "layout": layout}


def row(document: dict[str, Any]) -> dict[str, Any]:
    """One table row from a `results.json` document."""
    config, stats = document["config"], document["statistics"]
    options = config.get("world_options", {})
    network, planning = stats["conditions"]["network"], stats["conditions"]["planning"]
    ratio = stats["ratio_of_medians"]
    return {
        "layout": options.get("layout", "paper") + (" (local)" if options.get("starts") == "local" else ""),
        "density": options.get("density", ""),
        "trials": stats["pairs"],
        "network_recharged": network["achieved"],
        "planning_recharged": planning["achieved"],
        "stuck": network.get("stuck", 0) + planning.get("stuck", 0),
        "censored": network["censored"] + planning["censored"],
        "network_median": network["median"],
        "planning_median": planning["median"],
        "ratio": ratio["value"],
        "ratio_low": ratio["ci_low"],
        "ratio_high": ratio["ci_high"],
        "wilcoxon_p": stats["wilcoxon"]["p_value"],
    }


def summarize_directories(directories: Sequence[str | Path]) -> list[dict[str, Any]]:
    """The rows of the experiments written into ``directories``, in that order."""
    return [row(json.loads((Path(d) / "results.json").read_text(encoding="utf-8"))) for d in directories]


def format_rows(rows: Sequence[dict[str, Any]]) -> str:
    """The table as text (recharged: network / planning out of the trials)."""
    lines = [f"{'layout':<18} {'trials':>6} {'recharged':>11} {'stuck':>5} {'censored':>8} {'medians':>15} "
             f"{'ratio (95% CI)':>19} {'Wilcoxon p':>10}"]
    for r in rows:
        recharged = f"{r['network_recharged']}/{r['planning_recharged']}"
        medians = f"{r['network_median']:.1f}/{r['planning_median']:.1f}"
        ratio = f"{r['ratio']:.2f} ({r['ratio_low']:.2f}-{r['ratio_high']:.2f})"
        lines.append(f"{r['layout']:<18} {r['trials']:>6} {recharged:>11} {r['stuck']:>5} {r['censored']:>8} "
                     f"{medians:>15} {ratio:>19} {r['wilcoxon_p']:>10.3g}")
    return "\n".join(lines)


def write_summary(rows: Sequence[dict[str, Any]], out: str | Path, *, plots: bool = True) -> list[Path]:
    """``layouts.csv`` and (with ``plots``) ``layouts.png`` in ``out``."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    path = out / "layouts.csv"
    with path.open("w", newline="", encoding="utf-8") as handle:
        writer = csv.DictWriter(handle, fieldnames=FIELDS, lineterminator="\n")
        writer.writeheader()
        for r in rows:
            writer.writerow({key: (repr(value) if isinstance(value, float) else value) for key, value in r.items()})
    written = [path]
    if plots and rows:
        written.append(plot_ratios(rows, out / "layouts.png"))
    return written


def plot_ratios(rows: Sequence[dict[str, Any]], path: str | Path) -> Path:
    """The ratio of medians per layout with its 95% bootstrap interval, and the paper's."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, ax = plt.subplots(figsize=(8.0, 4.2))
    positions = range(len(rows))
    ratios = [r["ratio"] for r in rows]
    below = [r["ratio"] - r["ratio_low"] for r in rows]
    above = [r["ratio_high"] - r["ratio"] for r in rows]
    ax.errorbar(positions, ratios, yerr=[below, above], fmt="o", color="tab:blue", ecolor="tab:blue",
                capsize=4, label="ratio of medians, 95% bootstrap interval")
    ax.axhline(PAPER_RATIO, color="tab:orange", linestyle="--", linewidth=1,
               label=f"the paper, whole task ({PAPER_RATIO:.2f})")
    ax.axhline(1.0, color="gray", linewidth=0.8)
    for position, r in zip(positions, rows):
        ax.annotate(f"p={r['wilcoxon_p']:.1g}", (position, r["ratio_high"]), textcoords="offset points",
                    xytext=(0, 4), ha="center", fontsize=7)
    ax.set_xticks(list(positions))
    ax.set_xticklabels([r["layout"] for r in rows], rotation=20, ha="right", fontsize=8)
    ax.set_ylabel("selections to recharge:\nnetwork alone / with planning")
    ax.set_ylim(0.0, max(max(r["ratio_high"] for r in rows), PAPER_RATIO) * 1.2)
    trials = sorted({r["trials"] for r in rows})
    ax.set_title(f"Planning's advantage per layout ({'/'.join(map(str, trials))} paired trials each)", fontsize=10)
    ax.legend(fontsize=8, loc="lower right")
    figure.tight_layout()
    figure.savefig(path, dpi=110)
    plt.close(figure)
    return Path(path)
