"""Paired experiments: the network alone vs with planning, on the same episodes of any world.

`bnc experiment FILE --world W --trials N --seed S` runs N trials in each of two
*conditions* (arms): the network alone, and the network with the behavior search tree (the
program's plan block).  Trial i of both arms uses the same seed, ``task_seed(S, i)``, hence
the same start (a Khepera pose, a MiniGrid layout) and the same noise, so the comparison is
paired.  An episode ends when every goal is achieved, or when the ``until`` behavior is
selected (``--until``, else the world's `default_until`: the Khepera task ends at the first
`recharge_battery`), or after ``max_ticks``, or when the world ends it.  The measure is the
number of behavior selections; the world's own measures (`measures()`: a Gymnasium world's
``env_steps`` and ``reward``) and its optimum (`optimum()`, when it can compute one) are
reported beside it.  Under rule ebn a tick may run several behaviors, one of them the
selection, so a trial also counts ``running``, the behaviors that ran summed over its
ticks, and ``running_behaviors``, the ticks each ran (`running_counts`); the statistics
summarise ``running`` per condition; and beside ``optimum`` (one behavior a step) comes
``concurrent_optimum``, the fewest ticks of concurrent sets, where the world computes it
(the symbolic world).  Other rules' records have none of these keys.  A trial that went round in circles ends *stuck* (`runtime.livelock`);
any other trial that does not achieve is *censored*.  Both count with the selections they
made (a lower bound); the table says how many of each there were (and where each stuck trial
stuck), and the plots mark them.

The trials are independent tasks for `runtime.execution` (local processes, or a Dask
cluster), and each result depends only on the task's arguments, so the results -- and the
files written from them (`runtime.experiment_report`) -- are identical for any number of
workers.  Wall-clock figures (time per planning decision) are kept apart, in ``timing``.
The statistics are `runtime.statistics`.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, field
from typing import Any, Callable

from bndsl import ir, rules
from bndsl.runtime.livelock import STOP_STUCK
from bndsl.runtime.statistics import bootstrap_rng, ratio_of_medians, summarize, wilcoxon_signed_rank

CONDITIONS = ("network", "planning")
CONDITION_TITLES = {"network": "network alone", "planning": "with planning"}
DEFAULT_MAX_TICKS = 20_000
PICTURED_TRIALS = 1
"""Trials (from the first) whose activations and pictures are kept for the figures."""
PLOT_ONLY = ("sequence", "activations", "series", "pictures", "timing", "trace")
"""Per-trial data kept for the figures (and timing), not written to results.json."""


@dataclass(frozen=True)
class Shared:
    """What every trial task needs (sent to each worker once)."""

    network: ir.Network
    world: str
    world_options: tuple[tuple[str, str], ...]
    max_ticks: int
    until: str | None
    real: str = "double"


def trial_task(shared: Shared, arm: int, trial: int, seed: int) -> dict[str, Any]:
    """One trial of one condition: the run loop of `bnc run`, with the figures' data for
    the first trials.  The result depends on the arguments only, except ``timing``."""
    from bndsl.runtime.episodes import run_episode
    from bndsl.runtime.plots import RunPictures

    network = shared.network
    watched: list[_FirstTrial] = []

    def watch(world, interpreter, plan):
        if trial >= PICTURED_TRIALS:
            return None
        watched.append(_FirstTrial(RunPictures(network, world),
                                   _first_trial_trace(network, interpreter, world, plan, shared, arm, seed)))
        return watched[-1]

    started = time.perf_counter()
    record, world = run_episode(network, shared.world, seed, plan=bool(arm), max_ticks=shared.max_ticks,
                                until=shared.until, world_options=dict(shared.world_options), watch=watch,
                                real=shared.real)
    pictures, trace = (watched[0].pictures, watched[0].trace) if watched else (None, None)
    if trace is not None:
        trace.close()              # the header of a run of no tick, a world's own last state
    seconds = time.perf_counter() - started
    names = [b.name for b in network.behaviors]
    planning = record.planning.as_json() if record.planning is not None else None
    found = (world.optimum() or {}) if arm == 0 else {}
    concurrent = {}
    if rules.is_ebn(network.params.rule):     # ticks of concurrent sets (the symbolic world's)
        concurrent = {key: found[key] for key in ("concurrent_optimum", "concurrent_optimum_unknown")
                      if key in found}
        concurrent.setdefault("concurrent_optimum", None)
    return {
        "trial": trial,
        "condition": CONDITIONS[arm],
        "seed": seed,
        "achieved": record.achieved,
        "selections": record.selections,
        "ticks": record.ticks,
        "stop": record.stop,
        "stuck": None if record.stuck is None else record.stuck.as_json(),
        "measures": record.measures,
        "optimum": found.get("optimum"),
        **({"optimum_unknown": found["optimum_unknown"]} if "optimum_unknown" in found else {}),
        **concurrent,
        "behaviors": {name: record.sequence.count(name) for name in names},
        **running_counts(record, names),
        "decisions": planning["decisions"] if planning else 0,
        "world_summary": record.world_summary,
        "sequence": [names.index(name) for name in record.sequence],
        "activations": [a.tolist() for a in pictures.activations] if pictures is not None else [],
        "series": pictures.series() if pictures is not None else {},
        "pictures": pictures.finish(record) if pictures is not None else [],
        "timing": {"seconds": seconds, "ms_per_decision": planning["ms_per_decision"] if planning else None,
                   "ticks_per_second": record.ticks / seconds if seconds > 0 else None},
        "trace": trace.sink.records if trace is not None else None,   # the first trial's, for `bnc view`
    }


def running_counts(record, names: list[str]) -> dict[str, Any]:
    """Under rule ebn (``record.running`` set): ``running``, every behavior of every
    tick's running set counted once per tick, and ``running_behaviors``, per behavior the
    ticks it ran, selected or beside the selected one.  Nothing under the single-winner
    rules, where each selection is the one behavior that ran."""
    if record.running is None:
        return {}
    ran = [name for running in record.running for name in running]
    return {"running": len(ran), "running_behaviors": {name: ran.count(name) for name in names}}


class _FirstTrial:
    """The first trial's watcher: its figures' data and its trace."""

    def __init__(self, pictures, trace):
        self.pictures = pictures
        self.trace = trace

    def on_tick(self, result) -> None:
        self.pictures.tick(result)
        self.trace.on_tick(result)

    def on_tree(self, tree) -> None:
        self.trace.on_tree(tree)


def _first_trial_trace(network: ir.Network, interpreter, world, plan: ir.Plan | None, shared: Shared, arm: int,
                       seed: int):
    """The first trial's trace, kept in memory, as `bnc run --trace` writes it (trees
    included when it plans); the report writes it to ``traces/trial-0-CONDITION.jsonl``."""
    from bndsl.runtime.trace import ListSink
    from bndsl.runtime.trace_run import RunTrace, run_settings

    run = run_settings(shared.world, seed, plan, shared.max_ticks, shared.until, dict(shared.world_options),
                       backend="py", rule=interpreter.rule, trial=0, condition=CONDITIONS[arm],
                       **({"real": shared.real} if shared.real != "double" else {}))
    trace = RunTrace(ListSink(), network, interpreter, world, shared.world, command="experiment", run=run,
                     plan=plan)
    return trace


@dataclass
class ExperimentResult:
    """Everything the report (`runtime.experiment_report`) needs."""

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

    @property
    def counts_running(self) -> bool:
        """Whether the trials count running behaviors (rule ebn, `running_counts`)."""
        return bool(self.trials) and all("running" in t for t in self.trials)

    def measure_names(self) -> list[str]:
        """The world's numeric measures, in the order the first trial reports them."""
        names: list[str] = []
        for trial in self.trials:
            for name, value in trial.get("measures", {}).items():
                if name not in names and isinstance(value, (int, float)) and not isinstance(value, bool):
                    names.append(name)
        return names


def compute_statistics(result: ExperimentResult) -> dict[str, Any]:
    """The table's numbers, from the paired trials; deterministic for the experiment seed."""
    pairs = result.paired()
    network = [a["selections"] for a, _ in pairs]
    planning = [b["selections"] for _, b in pairs]
    rng = bootstrap_rng(result.config["seed"])
    summaries = {"network": summarize(network, rng), "planning": summarize(planning, rng)}
    ratio, ratio_low, ratio_high = ratio_of_medians(network, planning, rng)
    test = wilcoxon_signed_rank(network, planning)
    conditions = {}
    for index, name in enumerate(CONDITIONS):
        achieved = [p[index] for p in pairs if p[index]["achieved"]]
        stuck = sum(1 for p in pairs if p[index]["stop"] == STOP_STUCK)
        entry = {**asdict(summaries[name]), "achieved": len(achieved), "stuck": stuck,
                 "censored": len(pairs) - len(achieved) - stuck,
                 "success_rate": len(achieved) / len(pairs) if pairs else None,
                 "measures": {}}
        for measure in result.measure_names():
            values = [t["measures"][measure] for t in achieved if t["measures"].get(measure) is not None]
            entry["measures"][measure] = _location(values)
        entry["selections_achieved"] = _location([t["selections"] for t in achieved])
        conditions[name] = entry
    if result.counts_running:      # drawn after the selections' resamples, which stay as they are
        for index, name in enumerate(CONDITIONS):
            conditions[name]["running"] = asdict(summarize([p[index]["running"] for p in pairs], rng))
    optima = [a["optimum"] for a, _ in pairs if a.get("optimum") is not None]
    concurrent = [a["concurrent_optimum"] for a, _ in pairs if a.get("concurrent_optimum") is not None]
    return {
        "pairs": len(pairs),
        "conditions": conditions,
        "optimum": _location(optima) if optima else None,
        **({"concurrent_optimum": _location(concurrent)} if concurrent else {}),
        "ratio_of_medians": {"value": ratio, "ci_low": ratio_low, "ci_high": ratio_high},
        "planning_wins": sum(1 for a, b in zip(network, planning) if b < a),
        "ties": sum(1 for a, b in zip(network, planning) if b == a),
        "network_wins": sum(1 for a, b in zip(network, planning) if b > a),
        "wilcoxon": asdict(test),
    }


def _location(values: list[float]) -> dict[str, Any]:
    """Count, mean and median of achieved trials' values (None when there are none)."""
    if not values:
        return {"n": 0, "mean": None, "median": None}
    ordered = sorted(values)
    middle = len(ordered) // 2
    median = ordered[middle] if len(ordered) % 2 else (ordered[middle - 1] + ordered[middle]) / 2
    return {"n": len(values), "mean": sum(values) / len(values), "median": median}


def run_experiment(network: ir.Network, *, trials: int, seed: int, executor, world: str = "khepera",
                   max_ticks: int = DEFAULT_MAX_TICKS, world_options: dict[str, str] | None = None,
                   until: str | None = None, real: str = "double",
                   progress: Callable[[dict], None] | None = None) -> ExperimentResult:
    """Run both conditions of ``trials`` trials on ``executor`` (`runtime.execution`).

    ``until`` None takes the world's `default_until`; ``real`` is the interpreter's
    precision (`bndsl.reals`)."""
    from bndsl.runtime.execution import Task, task_seed
    from bndsl.runtime.worlds import create_world

    options = tuple(sorted((world_options or {}).items()))
    if until is None:
        until = create_world(world, network, dict(options)).default_until
    config = {"network": network.name, "source": network.source, "world": world, "trials": trials,
              "seed": seed, "max_ticks": max_ticks, "world_options": dict(options), "until": until, "real": real,
              "plan": asdict(network.plan or ir.Plan()) | {"score": _describe_score(network)}}
    result = ExperimentResult(config)
    shared = Shared(network, world, options, max_ticks, until, real)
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


def mean_ms_per_decision(result: ExperimentResult) -> float | None:
    """Mean wall-clock time per planning decision over the planning trials (timing only)."""
    values = [(t["timing"]["ms_per_decision"], t["decisions"]) for t in result.trials
              if t["condition"] == "planning" and t["decisions"]]
    decisions = sum(n for _, n in values)
    return sum(ms * n for ms, n in values) / decisions if decisions else None
