"""What an experiment's results say: the table, the files (JSON, CSV, timing, figures) and
the short demo run.  The numbers come from `runtime.experiment`; nothing here runs a trial
except `demo`."""

from __future__ import annotations

import csv
import json
from pathlib import Path

from bndsl.runtime.experiment import CONDITION_TITLES, CONDITIONS, PLOT_ONLY, ExperimentResult, run_experiment


def _number(value, digits: int = 1) -> str:
    return "-" if value is None else f"{value:.{digits}f}"


def format_table(result: ExperimentResult) -> str:
    """The human-readable table (also the README's)."""
    stats = result.statistics
    measures = result.measure_names()
    header = (f"{'condition':<15} {'trials':>6} {'achieved':>8} {'median':>8} {'mean':>8} "
              f"{'IQR':>15} {'95% CI of median':>18}")
    header += "".join(f" {'mean ' + name:>16}" for name in measures)
    lines = [header]
    for name in CONDITIONS:
        c = stats["conditions"][name]
        iqr = f"{_number(c['q25'], 0)}-{_number(c['q75'], 0)}"
        ci = f"{_number(c['ci_low'], 0)}-{_number(c['ci_high'], 0)}"
        line = (f"{CONDITION_TITLES[name]:<15} {c['n']:>6} {c['achieved']:>8} {_number(c['median']):>8} "
                f"{_number(c['mean']):>8} {iqr:>15} {ci:>18}")
        line += "".join(f" {_number(c['measures'][m]['mean'], 2):>16}" for m in measures)
        lines.append(line)
    lines.append("selections: median, mean, IQR and interval over all trials (censored ones count with "
                 "their selections so far)" + ("; the world's measures over achieved trials" if measures else ""))
    if stats.get("optimum"):
        lines.append(f"optimum (shortest solution, from the world): mean {_number(stats['optimum']['mean'], 2)} "
                     f"over {stats['optimum']['n']} trials")
    r = stats["ratio_of_medians"]
    w = stats["wilcoxon"]
    lines.append(f"ratio of medians (network / planning): {_number(r['value'], 2)}  "
                 f"(95% CI {_number(r['ci_low'], 2)}-{_number(r['ci_high'], 2)})")
    lines.append(f"planning needed fewer selections in {stats['planning_wins']} of {stats['pairs']} trials "
                 f"({stats['ties']} ties, {stats['network_wins']} losses)")
    lines.append(f"Wilcoxon signed-rank: W+ = {w['statistic']:g}, n = {w['n']}, two-sided p = {w['p_value']:.3g} "
                 f"({w['method']})")
    censored = {name: stats["conditions"][name]["censored"] for name in CONDITIONS}
    if any(censored.values()):
        lines.append(f"censored (not achieved within {result.config['max_ticks']} ticks or ended by the world): "
                     + ", ".join(f"{CONDITION_TITLES[k]} {v}" for k, v in censored.items()))
    if result.failures:
        lines.append(f"{len(result.failures)} task(s) failed: " + "; ".join(result.failures))
    return "\n".join(lines)


def csv_fields(result: ExperimentResult) -> list[str]:
    measures = result.measure_names()
    fields = ["trial", "seed", "optimum"]
    for name in CONDITIONS:
        fields += [f"{name}_selections", f"{name}_ticks", f"{name}_achieved", f"{name}_stop"]
        fields += [f"{name}_{measure}" for measure in measures]
    return fields + ["planning_decisions"]


def write_results(result: ExperimentResult, out: str | Path, *, plots: bool = True) -> list[Path]:
    """``results.json``, ``results.csv``, ``timing.json`` and (with ``plots``) the figures."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    rows = [{key: value for key, value in t.items() if key not in PLOT_ONLY} for t in result.trials]
    document = {"config": result.config, "statistics": result.statistics, "failures": result.failures,
                "trials": rows}
    path = out / "results.json"
    path.write_text(json.dumps(document, indent=1) + "\n", encoding="utf-8")
    written.append(path)
    path = out / "results.csv"
    measures = result.measure_names()
    with path.open("w", newline="", encoding="utf-8") as handle:
        writer = csv.DictWriter(handle, fieldnames=csv_fields(result), lineterminator="\n")
        writer.writeheader()
        for pair in result.paired():
            row = {"trial": pair[0]["trial"], "seed": pair[0]["seed"], "optimum": pair[0].get("optimum"),
                   "planning_decisions": pair[1]["decisions"]}
            for name, trial in zip(CONDITIONS, pair):
                row.update({f"{name}_selections": trial["selections"], f"{name}_ticks": trial["ticks"],
                            f"{name}_achieved": trial["achieved"], f"{name}_stop": trial["stop"]})
                row.update({f"{name}_{m}": trial["measures"].get(m) for m in measures})
            writer.writerow(row)
    written.append(path)
    path = out / "timing.json"
    timing = [{"trial": t["trial"], "condition": t["condition"], **t["timing"]} for t in result.trials]
    path.write_text(json.dumps(timing, indent=1) + "\n", encoding="utf-8")
    written.append(path)
    if plots and result.trials:
        from bndsl.runtime.plots import plot_experiment

        written.extend(plot_experiment(result, out))
    return written


def demo(out_dir: str | Path, *, trials: int = 4, seed: int = 1, workers: int = 2, max_ticks: int = 6000,
         stream=None) -> ExperimentResult:
    """The short Khepera experiment `make demo` runs (a few trials, well under two minutes on
    two cores): prints the table and where the files are, returns the result."""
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
