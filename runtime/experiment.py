"""The paper's experiment: selections to the first recharge, network alone vs with planning.

`bnc experiment FILE --world khepera --trials N --seed S` runs N trials in each of two
*conditions* (arms): the network alone, and the network with the behavior search tree
(the program's plan block: breadth 2, depth 8).  Trial i of both arms uses the same seed,
``task_seed(S, i)``, hence the same start pose (`khepera.start_poses`) and the same noise
stream, so the comparison is paired.  A trial ends when `recharge_battery` is selected or
after ``max_ticks``; its measure is the number of behavior selections until then (the
paper's 2586 vs 1376).  A trial that never recharges is *censored*: it counts with the
selections it made (a lower bound), and the table says how many there were.

The trials are independent tasks for `runtime.execution` (local processes, or a Dask
cluster), and each result depends only on the task's arguments, so the results -- and the
files written from them -- are identical for any number of workers.  Wall-clock figures
(time per planning decision) vary from run to run and are kept apart, in ``timing.json``.

Statistics (no scipy: the few formulas are below, each tested against hand-computed values):
median, mean, interquartile range, a percentile-bootstrap 95% interval of the median (and
of the ratio of medians, resampling trials in pairs), how many trials planning won, and
the two-sided Wilcoxon signed-rank test of the paired differences (the exact permutation
distribution for n <= 50, ties included, else the normal approximation with tie and
continuity corrections; zero differences are dropped, Wilcoxon's convention).
"""

from __future__ import annotations

import csv
import json
import math
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterable, Sequence

import numpy as np

from bndsl import ir

UNTIL = "recharge_battery"
CONDITIONS = ("network", "planning")
CONDITION_TITLES = {"network": "network alone", "planning": "with planning"}
BOOTSTRAP_RESAMPLES = 10_000
DEFAULT_MAX_TICKS = 20_000
PATH_EVERY = 4
EXACT_LIMIT = 50
PLOT_ONLY = ("sequence", "path", "activations", "battery", "timing")
"""Per-trial data kept for the figures (and timing), not written to results.json."""
"""Keep every 4th position of a trial's path for the trajectory plots."""


# --- statistics ------------------------------------------------------------------------------


@dataclass(frozen=True)
class Summary:
    """Location and spread of one condition's selections."""

    n: int
    median: float
    mean: float
    q25: float
    q75: float
    ci_low: float
    ci_high: float


@dataclass(frozen=True)
class WilcoxonResult:
    """Two-sided Wilcoxon signed-rank test of paired differences x - y."""

    statistic: float            # W+, the rank sum of the positive differences
    n: int                      # pairs with a non-zero difference
    zeros: int                  # pairs dropped for a zero difference
    p_value: float
    method: str                 # "exact" or "normal"


def bootstrap_rng(seed: int) -> np.random.Generator:
    """The generator of every bootstrap of an experiment seeded ``seed``."""
    return np.random.default_rng((int(seed), 0xB007))


def summarize(values: Sequence[float], rng: np.random.Generator, resamples: int = BOOTSTRAP_RESAMPLES) -> Summary:
    """Median, mean, quartiles (linear interpolation) and a percentile-bootstrap 95% interval
    of the median of ``values``."""
    data = np.asarray(values, dtype=float)
    if data.size == 0:
        nan = math.nan
        return Summary(0, nan, nan, nan, nan, nan, nan)
    medians = np.median(data[rng.integers(0, data.size, (resamples, data.size))], axis=1)
    low, high = np.percentile(medians, [2.5, 97.5])
    q25, q75 = np.percentile(data, [25.0, 75.0])
    return Summary(int(data.size), float(np.median(data)), float(data.mean()), float(q25), float(q75),
                   float(low), float(high))


def ratio_of_medians(x: Sequence[float], y: Sequence[float], rng: np.random.Generator,
                     resamples: int = BOOTSTRAP_RESAMPLES) -> tuple[float, float, float]:
    """median(x) / median(y) and its paired percentile-bootstrap 95% interval."""
    a, b = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    if a.size == 0 or a.size != b.size:
        return math.nan, math.nan, math.nan
    picks = rng.integers(0, a.size, (resamples, a.size))
    with np.errstate(divide="ignore", invalid="ignore"):
        ratios = np.median(a[picks], axis=1) / np.median(b[picks], axis=1)
    low, high = np.percentile(ratios, [2.5, 97.5])
    return float(np.median(a) / np.median(b)), float(low), float(high)


def average_ranks(values: np.ndarray) -> np.ndarray:
    """Ranks 1..n of ``values``, ties sharing the average of their ranks."""
    order = np.argsort(values, kind="mergesort")
    ranks = np.empty(len(values), dtype=float)
    sorted_values = values[order]
    start = 0
    while start < len(values):
        end = start
        while end + 1 < len(values) and sorted_values[end + 1] == sorted_values[start]:
            end += 1
        ranks[order[start:end + 1]] = (start + end) / 2.0 + 1.0
        start = end + 1
    return ranks


def signed_rank_distribution(weights: Sequence[int]) -> np.ndarray:
    """How many of the 2^n sign patterns give each signed-rank sum 0 .. sum(weights), for
    integer rank ``weights`` (the ranks, or twice the average ranks when there are ties).
    Exact in float64 for n <= 50, where every count is below 2^53."""
    counts = np.zeros(int(sum(weights)) + 1)
    counts[0] = 1.0
    for weight in weights:
        weight = int(weight)
        if weight:
            counts[weight:] = counts[weight:] + counts[:-weight].copy()
        else:
            counts *= 2.0
    return counts


def wilcoxon_signed_rank(x: Sequence[float], y: Sequence[float]) -> WilcoxonResult:
    """The two-sided signed-rank test of H0: the differences x - y are symmetric about 0.

    For n <= 50 the p-value is exact: the permutation distribution of W+ over all 2^n sign
    patterns of the observed ranks (twice the average ranks when magnitudes tie, so the
    sums stay integers).  Beyond that, the normal approximation with the tie correction of
    the variance and a continuity correction of 0.5."""
    d = np.asarray(x, dtype=float) - np.asarray(y, dtype=float)
    zeros = int(np.count_nonzero(d == 0.0))
    d = d[d != 0.0]
    n = len(d)
    if n == 0:
        return WilcoxonResult(0.0, 0, zeros, 1.0, "exact")
    magnitudes = np.abs(d)
    ranks = average_ranks(magnitudes)
    w_plus = float(ranks[d > 0].sum())
    if n <= EXACT_LIMIT:
        doubled = np.rint(2.0 * ranks).astype(int)
        counts = signed_rank_distribution(doubled.tolist())
        w = int(round(2.0 * w_plus))
        total = 2.0 ** n
        lower = counts[: w + 1].sum() / total
        upper = counts[w:].sum() / total
        return WilcoxonResult(w_plus, n, zeros, min(1.0, 2.0 * min(lower, upper)), "exact")
    mean = n * (n + 1) / 4.0
    _, tie_sizes = np.unique(magnitudes, return_counts=True)
    variance = n * (n + 1) * (2 * n + 1) / 24.0 - float(((tie_sizes ** 3) - tie_sizes).sum()) / 48.0
    corrected = max(0.0, abs(w_plus - mean) - 0.5)
    z = corrected / math.sqrt(variance) if variance > 0 else 0.0
    return WilcoxonResult(w_plus, n, zeros, min(1.0, math.erfc(z / math.sqrt(2.0))), "normal")


# --- trials ----------------------------------------------------------------------------------


@dataclass(frozen=True)
class Shared:
    """What every trial task needs (sent to each worker once)."""

    network: ir.Network
    world_options: tuple[tuple[str, str], ...]
    max_ticks: int


def trial_task(shared: Shared, arm: int, trial: int, seed: int) -> dict[str, Any]:
    """One trial of one condition: the run loop of `bnc run --until recharge_battery`.

    The result depends on the arguments only, except ``timing`` (wall clock)."""
    from bndsl.runtime.interpreter import Interpreter
    from bndsl.runtime.runner import run
    from bndsl.runtime.worlds import create_world
    from bndsl.runtime.worlds.khepera import start_poses

    network = shared.network
    host = create_world("khepera", network, dict(shared.world_options))
    activations: list[list[float]] = []
    on_tick = (lambda result: activations.append(result.activation.tolist())) if trial == 0 else None
    started = time.perf_counter()
    record = run(network, host, interpreter=Interpreter(network), plan=network.plan or ir.Plan(),
                 planning=bool(arm), seed=seed, max_ticks=shared.max_ticks, until=network.behavior_index(UNTIL),
                 on_tick=on_tick)
    seconds = time.perf_counter() - started
    pose = host.start_pose or start_poses(host.simulator.layout, 1, seed)[0]
    history = host.history
    names = [b.name for b in network.behaviors]
    planning = record.planning.as_json() if record.planning is not None else None
    return {
        "trial": trial,
        "condition": CONDITIONS[arm],
        "seed": seed,
        "start": [pose.x, pose.y, math.degrees(pose.heading)],
        "achieved": record.achieved,
        "selections": record.selections,
        "ticks": record.ticks,
        "stop": record.stop,
        "behaviors": {name: record.sequence.count(name) for name in names},
        "decisions": planning["decisions"] if planning else 0,
        "sequence": [names.index(name) for name in record.sequence],
        "path": [[x, y] for x, y in zip(history.x[::PATH_EVERY], history.y[::PATH_EVERY])],
        "activations": activations,                  # per tick, first trial only (Figures 6, 7)
        "battery": list(history.battery) if trial == 0 else [],
        "timing": {"seconds": seconds, "ms_per_decision": planning["ms_per_decision"] if planning else None,
                   "ticks_per_second": record.ticks / seconds if seconds > 0 else None},
    }


@dataclass
class ExperimentResult:
    """Everything `write_results` and `format_table` need."""

    config: dict[str, Any]
    trials: list[dict[str, Any]] = field(default_factory=list)      # sorted by (trial, condition)
    failures: list[str] = field(default_factory=list)
    statistics: dict[str, Any] = field(default_factory=dict)

    def selections(self, condition: str) -> list[int]:
        return [t["selections"] for t in self.trials if t["condition"] == condition]

    def paired(self) -> list[tuple[dict, dict]]:
        """(network, planning) trial pairs where both finished (failed tasks drop the pair)."""
        by_key = {(t["trial"], t["condition"]): t for t in self.trials}
        trials = sorted({t["trial"] for t in self.trials})
        return [(by_key[i, "network"], by_key[i, "planning"]) for i in trials
                if (i, "network") in by_key and (i, "planning") in by_key]


def compute_statistics(result: ExperimentResult) -> dict[str, Any]:
    """The table's numbers, from the paired trials; deterministic for the experiment seed."""
    pairs = result.paired()
    network = [a["selections"] for a, _ in pairs]
    planning = [b["selections"] for _, b in pairs]
    rng = bootstrap_rng(result.config["seed"])
    summaries = {"network": summarize(network, rng), "planning": summarize(planning, rng)}
    ratio, ratio_low, ratio_high = ratio_of_medians(network, planning, rng)
    test = wilcoxon_signed_rank(network, planning)
    return {
        "pairs": len(pairs),
        "conditions": {
            name: {**asdict(summaries[name]),
                   "recharged": sum(1 for p in pairs if p[index]["achieved"]),
                   "censored": sum(1 for p in pairs if not p[index]["achieved"])}
            for index, name in enumerate(CONDITIONS)
        },
        "ratio_of_medians": {"value": ratio, "ci_low": ratio_low, "ci_high": ratio_high},
        "planning_wins": sum(1 for a, b in zip(network, planning) if b < a),
        "ties": sum(1 for a, b in zip(network, planning) if b == a),
        "network_wins": sum(1 for a, b in zip(network, planning) if b > a),
        "wilcoxon": asdict(test),
    }


def run_experiment(network: ir.Network, *, trials: int, seed: int, executor, max_ticks: int = DEFAULT_MAX_TICKS,
                   world_options: dict[str, str] | None = None,
                   progress: Callable[[dict], None] | None = None) -> ExperimentResult:
    """Run both conditions of ``trials`` trials on ``executor`` (`runtime.execution`)."""
    from bndsl.runtime.execution import Task, task_seed

    options = tuple(sorted((world_options or {}).items()))
    config = {"network": network.name, "source": network.source, "world": "khepera", "trials": trials,
              "seed": seed, "max_ticks": max_ticks, "world_options": dict(options), "until": UNTIL,
              "plan": asdict(network.plan or ir.Plan()) | {"score": _describe_score(network)}}
    result = ExperimentResult(config)
    shared = Shared(network, options, max_ticks)
    tasks = [Task(f"bn-experiment-{network.name}-{seed}-{trial}-{CONDITIONS[arm]}", (arm, trial, task_seed(seed, trial)))
             for trial in range(trials) for arm in (0, 1)]
    for outcome in executor.run(trial_task, shared, tasks):
        arm, trial, task_seed_value = outcome.task.args
        if outcome.ok:
            result.trials.append(outcome.value)
            if progress is not None:
                progress(outcome.value)
        else:
            result.failures.append(f"trial {trial} ({CONDITIONS[arm]}, seed {task_seed_value}): {outcome.error}")
    result.trials.sort(key=lambda t: (t["trial"], CONDITIONS.index(t["condition"])))
    result.failures.sort()
    result.statistics = compute_statistics(result)
    return result


def _describe_score(network: ir.Network) -> str | None:
    score = (network.plan or ir.Plan()).score
    return score if score is None or isinstance(score, str) else "expression"


# --- output ----------------------------------------------------------------------------------


def format_table(result: ExperimentResult) -> str:
    """The human-readable table (also the README's)."""
    stats = result.statistics
    lines = [f"{'condition':<15} {'trials':>6} {'recharged':>9} {'median':>8} {'mean':>8} "
             f"{'IQR':>15} {'95% CI of median':>18}"]
    for name in CONDITIONS:
        c = stats["conditions"][name]
        iqr = f"{c['q25']:.0f}-{c['q75']:.0f}"
        ci = f"{c['ci_low']:.0f}-{c['ci_high']:.0f}"
        lines.append(f"{CONDITION_TITLES[name]:<15} {c['n']:>6} {c['recharged']:>9} {c['median']:>8.1f} "
                     f"{c['mean']:>8.1f} {iqr:>15} {ci:>18}")
    r = stats["ratio_of_medians"]
    w = stats["wilcoxon"]
    lines.append(f"ratio of medians (network / planning): {r['value']:.2f}  (95% CI {r['ci_low']:.2f}-{r['ci_high']:.2f})")
    lines.append(f"planning needed fewer selections in {stats['planning_wins']} of {stats['pairs']} trials "
                 f"({stats['ties']} ties, {stats['network_wins']} losses)")
    lines.append(f"Wilcoxon signed-rank: W+ = {w['statistic']:g}, n = {w['n']}, two-sided p = {w['p_value']:.3g} "
                 f"({w['method']})")
    censored = {name: stats["conditions"][name]["censored"] for name in CONDITIONS}
    if any(censored.values()):
        lines.append(f"censored at {result.config['max_ticks']} ticks (counted with their selections so far): "
                     + ", ".join(f"{CONDITION_TITLES[k]} {v}" for k, v in censored.items()))
    if result.failures:
        lines.append(f"{len(result.failures)} task(s) failed: " + "; ".join(result.failures))
    return "\n".join(lines)


CSV_FIELDS = ("trial", "seed", "start_x", "start_y", "start_heading_deg",
              "network_selections", "network_achieved", "network_stop",
              "planning_selections", "planning_achieved", "planning_stop", "planning_decisions")


def write_results(result: ExperimentResult, out: str | Path, *, plots: bool = True) -> list[Path]:
    """``results.json``, ``results.csv``, ``timing.json`` and (with ``plots``) the figures."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    rows = [{key: value for key, value in t.items() if key not in PLOT_ONLY}
            for t in result.trials]
    document = {"config": result.config, "statistics": result.statistics, "failures": result.failures,
                "trials": rows}
    path = out / "results.json"
    path.write_text(json.dumps(document, indent=1) + "\n", encoding="utf-8")
    written.append(path)
    path = out / "results.csv"
    with path.open("w", newline="", encoding="utf-8") as handle:
        writer = csv.DictWriter(handle, fieldnames=CSV_FIELDS, lineterminator="\n")
        writer.writeheader()
        for a, b in result.paired():
            writer.writerow({
                "trial": a["trial"], "seed": a["seed"], "start_x": repr(a["start"][0]),
                "start_y": repr(a["start"][1]), "start_heading_deg": repr(a["start"][2]),
                "network_selections": a["selections"], "network_achieved": a["achieved"],
                "network_stop": a["stop"], "planning_selections": b["selections"],
                "planning_achieved": b["achieved"], "planning_stop": b["stop"],
                "planning_decisions": b["decisions"],
            })
    written.append(path)
    path = out / "timing.json"
    timing = [{"trial": t["trial"], "condition": t["condition"], **t["timing"]} for t in result.trials]
    path.write_text(json.dumps(timing, indent=1) + "\n", encoding="utf-8")
    written.append(path)
    if plots and result.trials:
        from bndsl.runtime.plots import plot_experiment

        written.extend(plot_experiment(result, out))
    return written


def mean_ms_per_decision(result: ExperimentResult) -> float | None:
    """Mean wall-clock time per planning decision over the planning trials (timing only)."""
    values = [(t["timing"]["ms_per_decision"], t["decisions"]) for t in result.trials
              if t["condition"] == "planning" and t["decisions"]]
    decisions = sum(n for _, n in values)
    return sum(ms * n for ms, n in values) / decisions if decisions else None


def demo(out_dir: str | Path, *, trials: int = 4, seed: int = 1, workers: int = 2, max_ticks: int = 6000,
         stream=None) -> ExperimentResult:
    """The short experiment `make demo` runs (a few trials, well under two minutes on two
    cores): prints the table and where the files are, returns the result."""
    import sys

    from bndsl import frontend
    from bndsl.runtime.execution import open_executor

    stream = stream or sys.stdout
    network = frontend.load(Path(__file__).resolve().parent.parent / "examples" / "khepera.bn")
    with open_executor(workers=workers) as executor:
        result = run_experiment(network, trials=trials, seed=seed, executor=executor, max_ticks=max_ticks)
    written = write_results(result, out_dir)
    print(f"Khepera experiment, {trials} trials (network alone vs with planning, same start poses):", file=stream)
    print(format_table(result), file=stream)
    print(f"results and plots in {Path(out_dir)}: " + ", ".join(p.name for p in written), file=stream)
    return result
