"""Two networks on the same episodes: `bnc experiment A.bn --versus B.bn`.

The paper's comparison (`runtime.experiment`) pits a network against itself with planning;
this one pits two programs for the same world against each other, both without planning
(e.g. `examples/khepera.bn` and its extended-behavior-network version
`examples/khepera_ebn.bn`).  Trial i of both arms uses the seed ``task_seed(S, i)``, so the
same start and noise, and the statistics are the paper's (`runtime.statistics`: medians with
bootstrap intervals, the ratio of medians, the paired Wilcoxon signed-rank test), for each
measure: the selections and the ticks to the end of the episode (the first
``until`` -- Khepera's `recharge_battery` -- when it is reached) and the *collisions*, the
ticks in which the robot touches a wall or an obstacle (a world with a `clearance()` query;
none elsewhere).  When either program is under rule ebn, whose ticks may run several
behaviors, a fourth measure, ``running``, counts the behaviors that ran (each tick's whole
running set; a single-winner program's is its selections, one behavior per selection),
and each ebn trial lists the ticks each behavior ran (``running_behaviors``).  As in the
paper's comparison, every result depends only on the task's arguments, so the files are
identical for any number of workers.
"""

from __future__ import annotations

import json
import warnings
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Callable

from bndsl import ir, rules
from bndsl.runtime.statistics import bootstrap_rng, finite_or_null, ratio_of_medians, summarize, wilcoxon_signed_rank

MEASURES = ("selections", "ticks", "collisions")
RUNNING = "running"
"""The measure added when a program runs concurrent behaviors (rule ebn)."""
CONTACT_MM = 0.5
"""A tick counts as a collision when the robot's rim is within this of a wall or obstacle."""


@dataclass(frozen=True)
class VersusShared:
    networks: tuple[ir.Network, ir.Network]
    world: str
    world_options: tuple[tuple[str, str], ...]
    max_ticks: int
    until: str | None


class _Contacts:
    """Counts the ticks whose world reports the robot touching something."""

    def __init__(self, world):
        self.clearance = getattr(getattr(world, "simulator", world), "clearance", None)
        self.count = 0

    def on_tick(self, result) -> None:
        if self.clearance is not None and self.clearance() <= CONTACT_MM:
            self.count += 1

    def on_tree(self, tree) -> None:
        pass


def measures(networks: tuple[ir.Network, ir.Network]) -> tuple[str, ...]:
    """The measures compared: `MEASURES`, and `RUNNING` when a program is under rule ebn
    (last, so the other measures' bootstrap draws are the same either way)."""
    return MEASURES + ((RUNNING,) if any(rules.is_ebn(n.params.rule) for n in networks) else ())


def versus_task(shared: VersusShared, arm: int, trial: int, seed: int) -> dict[str, Any]:
    """One trial of one network, without planning."""
    from bndsl.runtime.episodes import run_episode
    from bndsl.runtime.experiment import running_counts

    network = shared.networks[arm]
    contacts: list[_Contacts] = []

    def watch(world, interpreter, plan):
        contacts.append(_Contacts(world))
        return contacts[-1]

    record, _world = run_episode(network, shared.world, seed, plan=False, max_ticks=shared.max_ticks,
                                 until=shared.until, world_options=dict(shared.world_options), watch=watch)
    row = {"trial": trial, "condition": network.name, "seed": seed, "achieved": record.achieved,
           "stop": record.stop, "selections": record.selections, "ticks": record.ticks,
           "collisions": contacts[0].count if contacts and contacts[0].clearance is not None else None}
    if RUNNING in measures(shared.networks):
        row |= running_counts(record, [b.name for b in network.behaviors]) or {RUNNING: record.selections}
    return row


def run_versus(networks: tuple[ir.Network, ir.Network], *, trials: int, seed: int, executor, world: str,
               max_ticks: int, world_options: dict[str, str] | None = None, until: str | None = None,
               progress: Callable[[dict], None] | None = None) -> dict[str, Any]:
    """Both networks on ``trials`` paired trials; the results with their statistics."""
    from bndsl.runtime.execution import Task, task_seed

    options = tuple(sorted((world_options or {}).items()))
    shared = VersusShared(networks, world, options, max_ticks, until)
    names = [n.name for n in networks]
    tasks = [Task(f"bn-versus-{names[0]}-{names[1]}-{seed}-{trial}-{arm}", (arm, trial, task_seed(seed, trial)))
             for trial in range(trials) for arm in (0, 1)]
    rows, failures = [], []
    for outcome in executor.run(versus_task, shared, tasks):
        arm, trial, value = outcome.task.args
        if outcome.ok:
            rows.append(outcome.value)
            if progress is not None:
                progress(outcome.value)
        else:
            failures.append(f"trial {trial} ({names[arm]}, seed {value}): {outcome.error}")
    rows.sort(key=lambda r: (r["trial"], names.index(r["condition"])))
    config = {"networks": names, "sources": [n.source for n in networks], "world": world, "trials": trials,
              "seed": seed, "max_ticks": max_ticks, "world_options": dict(options), "until": until}
    return {"config": config, "statistics": versus_statistics(rows, names, seed, measures(networks)),
            "trials": rows, "failures": sorted(failures)}


def versus_statistics(rows: list[dict], names: list[str], seed: int,
                      compared: tuple[str, ...] = MEASURES) -> dict[str, Any]:
    """Per measure: each network's summary, the ratio of medians (first over second) and
    the signed-rank test of the paired differences; per network, how many trials reached
    the task."""
    by_key = {(r["trial"], r["condition"]): r for r in rows}
    trials = sorted({r["trial"] for r in rows})
    pairs = [(by_key[t, names[0]], by_key[t, names[1]]) for t in trials
             if (t, names[0]) in by_key and (t, names[1]) in by_key]
    rng = bootstrap_rng(seed)
    measures = {}
    for measure in compared:
        usable = [(a[measure], b[measure]) for a, b in pairs if a[measure] is not None and b[measure] is not None]
        if not usable:
            continue
        first, second = [a for a, _ in usable], [b for _, b in usable]
        with warnings.catch_warnings():       # 0 / 0 (no collisions in either) is a nan ratio
            warnings.simplefilter("ignore", RuntimeWarning)
            ratio, low, high = ratio_of_medians(first, second, rng)
        measures[measure] = {
            names[0]: asdict(summarize(first, rng)), names[1]: asdict(summarize(second, rng)),
            "ratio_of_medians": {"value": ratio, "ci_low": low, "ci_high": high},
            "first_lower": sum(1 for a, b in usable if a < b), "ties": sum(1 for a, b in usable if a == b),
            "second_lower": sum(1 for a, b in usable if a > b),
            "wilcoxon": asdict(wilcoxon_signed_rank(first, second)),
        }
    reached = {name: sum(1 for p in pairs if p[i]["achieved"]) for i, name in enumerate(names)}
    return {"pairs": len(pairs), "reached": reached, "measures": measures}


def _number(value) -> str:
    if value is None or value != value:          # no value, or an undefined ratio (0 / 0)
        return "-"
    return f"{value:.0f}" if abs(value) >= 100 else f"{value:.2f}"


def format_versus(result: dict[str, Any]) -> str:
    """The comparison as a text table (medians with 95% intervals)."""
    names = result["config"]["networks"]
    stats = result["statistics"]
    lines = [f"{names[0]} vs {names[1]}: {stats['pairs']} paired trials, "
             f"reached the task {stats['reached'][names[0]]} / {stats['reached'][names[1]]}",
             f"{'measure':<11} {names[0] + ' median [95% CI]':>28} {names[1] + ' median [95% CI]':>32} "
             f"{'ratio':>6} {'lower':>9} {'p':>8}"]
    for measure, entry in stats["measures"].items():
        a, b = entry[names[0]], entry[names[1]]
        cells = [f"{_number(s['median'])} [{_number(s['ci_low'])}, {_number(s['ci_high'])}]"
                 for s in (a, b)]
        lines.append(f"{measure:<11} {cells[0]:>28} {cells[1]:>32} {_number(entry['ratio_of_medians']['value']):>6} "
                     f"{entry['first_lower']:>4}/{entry['second_lower']:<4} {entry['wilcoxon']['p_value']:>8.3g}")
    for failure in result["failures"]:
        lines.append(f"failed: {failure}")
    return "\n".join(lines)


def write_versus(result: dict[str, Any], out: str | Path) -> list[Path]:
    """``results.json`` and ``results.csv`` (one row per trial and network)."""
    directory = Path(out)
    directory.mkdir(parents=True, exist_ok=True)
    json_path = directory / "results.json"
    json_path.write_text(json.dumps(finite_or_null(result), indent=1, allow_nan=False) + "\n")
    csv_path = directory / "results.csv"
    compared = MEASURES + ((RUNNING,) if RUNNING in result["statistics"]["measures"] else ())
    header = ["trial", "condition", "seed", "achieved", "stop", *compared]
    lines = [",".join(header)] + [",".join("" if r.get(k) is None else str(r[k]) for k in header)
                                  for r in result["trials"]]
    csv_path.write_text("\n".join(lines) + "\n")
    return [json_path, csv_path]
