"""What an experiment's results say: the table, the files (JSON, CSV, timing, figures) and
the short demo run.  The numbers come from `runtime.experiment`; nothing here runs a trial
except `demo`."""

from __future__ import annotations

import csv
import json
from pathlib import Path

from bndsl.runtime.experiment import CONDITION_TITLES, CONDITIONS, PLOT_ONLY, ExperimentResult, run_experiment
from bndsl.runtime.livelock import describe as describe_stuck
from bndsl.runtime.statistics import finite_or_null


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
    if result.counts_running:
        cells = []
        for name in CONDITIONS:
            c = stats["conditions"][name]["running"]
            cells.append(f"{CONDITION_TITLES[name]} median {_number(c['median'])}, mean {_number(c['mean'])}, "
                         f"IQR {_number(c['q25'], 0)}-{_number(c['q75'], 0)}")
        lines.append("behaviors run (rule ebn: each tick's whole running set, the selection and the behaviors "
                     "beside it): " + "; ".join(cells))
    if stats.get("optimum"):
        lines.append(f"optimum (shortest solution, from the world): mean {_number(stats['optimum']['mean'], 2)} "
                     f"over {stats['optimum']['n']} trials")
    if stats.get("concurrent_optimum"):
        lines.append(f"concurrent optimum (fewest ticks running sets of behaviors, rule ebn): mean "
                     f"{_number(stats['concurrent_optimum']['mean'], 2)} over {stats['concurrent_optimum']['n']} trials")
    for key, title in (("optimum_unknown", "optimum"), ("concurrent_optimum_unknown", "concurrent optimum")):
        unknown = sorted({t[key] for t in result.trials if key in t})
        if unknown:
            lines.append(f"{title} " + "; ".join(unknown))
    r = stats["ratio_of_medians"]
    w = stats["wilcoxon"]
    lines.append(f"ratio of medians (network / planning): {_number(r['value'], 2)}  "
                 f"(95% CI {_number(r['ci_low'], 2)}-{_number(r['ci_high'], 2)})")
    lines.append(f"planning needed fewer selections in {stats['planning_wins']} of {stats['pairs']} trials "
                 f"({stats['ties']} ties, {stats['network_wins']} losses)")
    lines.append(f"Wilcoxon signed-rank: W+ = {w['statistic']:g}, n = {w['n']}, two-sided p = {w['p_value']:.3g} "
                 f"({w['method']})")
    stuck = [(t, name) for name in CONDITIONS for t in result.trials
             if t["condition"] == name and t.get("stuck") is not None]
    if stuck:
        lines.append("stuck (went round in circles; counted with their selections so far): "
                     + ", ".join(f"{CONDITION_TITLES[k]} {stats['conditions'][k]['stuck']}" for k in CONDITIONS))
        for t, name in stuck:
            lines.append(f"  trial {t['trial']} ({CONDITION_TITLES[name]}): {describe_stuck(t['stuck'])}")
    censored = {name: stats["conditions"][name]["censored"] for name in CONDITIONS}
    if any(censored.values()):
        lines.append(f"censored (not achieved within {result.config['max_ticks']} ticks or ended by the world): "
                     + ", ".join(f"{CONDITION_TITLES[k]} {v}" for k, v in censored.items()))
    if result.failures:
        lines.append(f"{len(result.failures)} task(s) failed: " + "; ".join(result.failures))
    return "\n".join(lines)


def csv_fields(result: ExperimentResult) -> list[str]:
    measures = result.measure_names()
    fields = ["trial", "seed", "optimum"] + (["concurrent_optimum"] if result.counts_running else [])
    for name in CONDITIONS:
        fields += [f"{name}_selections", f"{name}_ticks", f"{name}_achieved", f"{name}_stop"]
        fields += [f"{name}_running"] if result.counts_running else []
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
    path.write_text(json.dumps(finite_or_null(document), indent=1, allow_nan=False) + "\n", encoding="utf-8")
    written.append(path)
    path = out / "results.csv"
    measures = result.measure_names()
    with path.open("w", newline="", encoding="utf-8") as handle:
        writer = csv.DictWriter(handle, fieldnames=csv_fields(result), lineterminator="\n")
        writer.writeheader()
        for pair in result.paired():
            row = {"trial": pair[0]["trial"], "seed": pair[0]["seed"], "optimum": pair[0].get("optimum"),
                   "planning_decisions": pair[1]["decisions"]}
            if result.counts_running:
                row["concurrent_optimum"] = pair[0].get("concurrent_optimum")
            for name, trial in zip(CONDITIONS, pair):
                row.update({f"{name}_selections": trial["selections"], f"{name}_ticks": trial["ticks"],
                            f"{name}_achieved": trial["achieved"], f"{name}_stop": trial["stop"]})
                if result.counts_running:
                    row[f"{name}_running"] = trial["running"]
                row.update({f"{name}_{m}": trial["measures"].get(m) for m in measures})
            writer.writerow(row)
    written.append(path)
    path = out / "timing.json"
    timing = [{"trial": t["trial"], "condition": t["condition"], **t["timing"]} for t in result.trials]
    path.write_text(json.dumps(timing, indent=1) + "\n", encoding="utf-8")
    written.append(path)
    written.extend(_write_traces(result, out))
    if plots and result.trials:
        from bndsl.runtime.plots import plot_experiment

        written.extend(plot_experiment(result, out))
    return written


def _write_traces(result: ExperimentResult, out: Path) -> list[Path]:
    """The traces the trials kept (the first trial's), for `bnc view OUT`."""
    from bndsl.runtime.trace import format_record

    written = []
    for trial in result.trials:
        if trial.get("trace"):
            (out / "traces").mkdir(exist_ok=True)
            path = out / "traces" / f"trial-{trial['trial']}-{trial['condition']}.jsonl"
            path.write_text("".join(format_record(r) + "\n" for r in trial["trace"]), encoding="utf-8")
            written.append(path)
    return written


README_SEED = 2026
"""The seed of the README's experiment and figures; the demo uses it too."""
ROOMS_SMOKE = (("cluttered", {}), ("random:1", {"density": "0.15"}))
"""Layouts the demo adds to the paper's for its smoke version of the many-rooms figure."""


def demo(out_dir: str | Path, *, trials: int = 4, seed: int = README_SEED, workers: int = 2, max_ticks: int = 6000,
         rooms_trials: int = 2, stream=None) -> ExperimentResult:
    """The short Khepera experiment `make demo` runs (about a minute on two cores): the
    paper's layout with the README's seed, so the first trial's figures are the README's,
    then ``rooms_trials`` trials on two more layouts for the many-rooms figure
    (``layouts.png``).  It prints the tables, says that they are a smoke run, and where the
    files are; returns the paper layout's result."""
    import sys

    from bndsl import frontend
    from bndsl.runtime.execution import open_executor
    from bndsl.runtime.worlds.khepera_rooms import directory_name, format_rows, summarize_directories, write_summary

    stream = stream or sys.stdout
    out_dir = Path(out_dir)
    network = frontend.load(Path(__file__).resolve().parent.parent / "examples" / "khepera.bn")
    with open_executor(workers=workers) as executor:
        result = run_experiment(network, trials=trials, seed=seed, executor=executor, max_ticks=max_ticks)
        written = write_results(result, out_dir)
        print(f"Khepera experiment, {trials} trials (network alone vs with planning, same start poses), seed {seed}.",
              file=stream)
        print(f"This is a smoke run: {trials} trials show that the experiment works, not what it measures "
              "(the README's figures are from 40 trials).", file=stream)
        print(format_table(result), file=stream)
        directories = [out_dir]
        for layout, options in ROOMS_SMOKE if rooms_trials else ():
            room = run_experiment(network, trials=rooms_trials, seed=seed, executor=executor, max_ticks=max_ticks,
                                  world_options={"layout": layout, **options})
            directories.append(out_dir / directory_name(layout))
            write_results(room, directories[-1], plots=False)
    if rooms_trials:
        rows = summarize_directories(directories)
        written += write_summary(rows, out_dir)
        print(f"The comparison on {len(rows)} layouts, {rooms_trials} trials each beyond the paper's "
              f"(a smoke run too):", file=stream)
        print(format_rows(rows), file=stream)
    print(f"results and plots in {out_dir}: " + ", ".join(
        str(p.relative_to(out_dir)) if p.is_relative_to(out_dir) else str(p) for p in written), file=stream)
    return result
