"""`bnc sweep FILE --world W --param NAME=VALUES ... --out DIR`: tune settings over many episodes.

Every (setting, trial) pair is one episode, run as a task on local processes
(``--workers W``, default one per CPU), on a Dask cluster (``--scheduler tcp://HOST:PORT``)
or in this process (``--workers 0``); see `runtime.sweep` and `runtime.execution`.
Results stream into ``DIR/results.csv`` and ``DIR/results.json``; at the end a table of
the best settings goes to stdout and a plot to ``DIR/sweep.png``.

Everything is checked before ``DIR`` is created — the program, each ``--param`` against
the settings catalogue, the output directory, the scheduler's reachability — so bad
input leaves nothing behind: exit 1 for an invalid program (as `bnc check`), exit 2 with
one line for bad usage.  The sweep's exit status is 0 when every task succeeded, 1 when
some failed (each reported with its setting and seed; ``--resume`` retries them), 130
when interrupted by Ctrl-C and 143 by SIGTERM (``--resume`` runs the rest).  A second
sweep writing to the same ``DIR`` stops at once (`runtime.sweep_store`'s lock).

`add_execution_options` and `open_executor_from_args` are shared with `bnc experiment`.
"""

from __future__ import annotations

import argparse
import hashlib
import sys
import time
from pathlib import Path

from bndsl.cli.errors import InputError, UsageError, interrupt_status
from bndsl.cli.output import discard_stdout
from bndsl.cli.commands._load import ProgramInvalid, load_or_report
from bndsl.cli.commands._arguments import (add_layout_option, add_out_option, add_seed_option, non_negative,
                                           positive, seconds as duration)
from bndsl.cli.commands._world import add_world_arguments, open_world
from bndsl.cli.commands.run import world_options as parse_world_arguments
from bndsl.runtime.worlds import world_module

PLOT_NAME = "sweep.png"


def register(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser("sweep", help="run a network over a grid of params/plan settings, many trials each")
    parser.add_argument("file", help="the .bn program")
    add_world_arguments(parser)
    parser.add_argument("--param", action="append", default=[], metavar="NAME=VALUES",
                        help="a setting to sweep (repeatable): a list 2,4,8 or an inclusive range START:STOP[:STEP]; "
                             "NAME is any params or plan setting (phi, gamma, ..., breadth, depth, ...); "
                             "default: none (every trial with the program's settings)")
    parser.add_argument("--trials", type=positive, default=1, help="episodes per setting (default 1)")
    add_seed_option(parser, "the sweep's seed; trial t of every setting runs with the same world seed")
    add_out_option(parser, "results.csv, results.json and the plot")
    parser.add_argument("--resume", action="store_true", help="finish the sweep already in DIR: run only the "
                                                              "missing, failed or mismatching episodes")
    parser.add_argument("--plan", action="store_true", help="select by the behavior search tree (needed to sweep "
                                                            "plan settings; default: off)")
    parser.add_argument("--max-ticks", type=positive, default=1000,
                        help="stop each episode after N ticks (default 1000)")
    parser.add_argument("--until", metavar="BEHAVIOR", help="stop each episode once BEHAVIOR has been selected "
                                                             "(default: run until the goals or --max-ticks)")
    parser.add_argument("--metric", choices=("selections", "ticks", "achieved"), default="selections",
                        help="what ranks the settings after the achieved rate (default selections)")
    add_layout_option(parser)
    parser.add_argument("--top", type=positive, default=5, help="settings shown in the table (default 5)")
    add_execution_options(parser)
    parser.set_defaults(func=run)


def add_execution_options(parser: argparse.ArgumentParser) -> None:
    """``--workers W | --scheduler ADDRESS``, for every command that runs tasks."""
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--workers", type=non_negative, metavar="W",
                       help="local worker processes (default: one per CPU; 0 runs in this process)")
    group.add_argument("--scheduler", metavar="ADDRESS",
                       help="run on the Dask cluster whose scheduler listens at tcp://HOST:PORT (default: local)")
    parser.add_argument("--connect-timeout", type=duration, default=10.0, metavar="SECONDS",
                        help="how long to wait for the scheduler and its first worker (default 10)")


def open_executor_from_args(args: argparse.Namespace, requires: tuple[str, ...] = ("bndsl.runtime.sweep",)):
    """The executor for the parsed ``--workers`` / ``--scheduler``; UsageError (exit 2) when
    the scheduler address is malformed or unreachable (``requires``: see
    `runtime.execution.open_executor`; name the module of your task function)."""
    from bndsl.runtime.execution import ExecutionError, open_executor

    try:
        return open_executor(workers=args.workers, scheduler=args.scheduler, connect_timeout=args.connect_timeout,
                             requires=requires)
    except ExecutionError as exc:
        raise UsageError(str(exc)) from None


def run(args: argparse.Namespace) -> int:
    from bndsl.runtime.sweep import ResultStore, SweepDefinition, SweepError, parse_parameter

    try:
        network = load_or_report(args.file)
    except ProgramInvalid:
        return 1
    world_options = parse_world_arguments(args)
    _check_world(args, network, world_options)
    try:
        parameters = tuple(parse_parameter(text) for text in args.param)
        definition = SweepDefinition(
            program=args.file, program_sha256=_sha256(args.file), network=network, world=args.world,
            parameters=parameters, trials=args.trials, seed=args.seed, planning=args.plan,
            max_ticks=args.max_ticks, until=args.until, world_options=tuple(sorted(world_options.items())),
            metric=args.metric)
        store = ResultStore.prepare(args.out, definition, args.resume)
    except SweepError as exc:
        raise UsageError(str(exc)) from None
    try:
        report = store.rejection_report()
        if report is not None:
            print(f"bnc sweep: {report}", file=sys.stderr)
        with open_executor_from_args(args, requires=("bndsl.runtime.sweep", world_module(args.world))) as executor:
            return _sweep(args, store, executor)
    finally:
        store.lock.release()


def _sweep(args: argparse.Namespace, store, executor) -> int:
    """Run, then report; Ctrl-C or SIGTERM in either stops with a line saying what is on
    disk (130 or 143)."""
    from bndsl.runtime.execution import ExecutionError

    total = store.definition.task_count
    try:
        new_rows, failures, seconds = _execute(args, store, executor)
    except KeyboardInterrupt as exc:
        finished = sum(r.ok for r in store.rows.values())
        print(f"bnc sweep: interrupted with {finished} of {total} episodes in {args.out}; "
              f"run the same command with --resume to finish", file=sys.stderr)
        return interrupt_status(exc)
    except ExecutionError as exc:
        finished = sum(r.ok for r in store.rows.values())
        raise InputError(f"{exc}; {finished} of {total} episodes are in {args.out}: "
                         f"run the same command with --resume to finish") from None
    try:
        return _report(args, store, new_rows, failures, seconds)
    except KeyboardInterrupt as exc:
        print(f"bnc sweep: interrupted while reporting; the episodes are in {args.out}: "
              f"run the same command with --resume to see the summary", file=sys.stderr)
        return interrupt_status(exc)


def _execute(args: argparse.Namespace, store, executor) -> tuple[list, int, float]:
    """The sweep's missing episodes with a progress bar and a line per failed one:
    (new rows, failures, seconds)."""
    from tqdm import tqdm

    from bndsl.runtime.sweep_loop import run_sweep

    definition = store.definition
    done = len(store.rows)
    total = definition.task_count
    names = [p.name for p in definition.parameters]
    settings = definition.settings
    failures = 0
    print(f"bnc sweep: {_plural(len(settings), 'setting')} x {_plural(definition.trials, 'trial')} = "
          f"{_plural(total, 'episode')} on {executor.description}"
          + (f" ({done} already in {args.out})" if done else ""), file=sys.stderr)
    progress = tqdm(total=total, initial=done, unit="episode", file=sys.stderr, disable=None,
                    dynamic_ncols=True, desc="sweep")

    def on_row(row) -> None:
        nonlocal failures
        progress.update(1)
        if not row.ok:
            failures += 1
            setting = " ".join(f"{n}={_show(v)}" for n, v in zip(names, settings[row.setting_index]))
            where = f"{setting} " if setting else ""
            tqdm.write(f"bnc: task failed: {where}trial {row.trial} seed {row.seed}: {row.error}", file=sys.stderr)

    started = time.perf_counter()
    try:
        new_rows = run_sweep(store, executor, on_row=on_row)
    except OSError as exc:
        raise InputError(f"cannot write to `{args.out}`: {exc.strerror or exc}") from None
    finally:
        progress.close()
    return new_rows, failures, time.perf_counter() - started


def _report(args: argparse.Namespace, store, new_rows: list, failures: int, seconds: float) -> int:
    """The plot in DIR, then the summary line and table on stdout; the exit status.

    The plot comes first so that it is written even when stdout's reader has gone
    (``bnc sweep ... | head``): a closed stdout then ends only the printing.
    """
    from bndsl.runtime.sweep_report import format_table, plot_summary, summarize

    definition = store.definition
    total = definition.task_count
    summary = summarize(store)
    plot_path = Path(args.out) / PLOT_NAME
    title = f"{definition.network.name}: {_plural(definition.trials, 'trial')} per setting"
    try:
        plotted = plot_summary(plot_path, summary, definition.parameters, title)
    except (OSError, ValueError) as exc:
        raise InputError(f"cannot plot to `{plot_path}`: {exc}") from None
    censored = sum(entry["censored"] for entry in summary)
    try:
        print(f"{definition.network.name} in the {definition.world} world"
              f"{' with planning' if definition.planning else ''}: {len(store.rows) - failures} of {total} episodes"
              f"{f', {failures} failed' if failures else ''}"
              f"{f', {censored} censored (goal not reached)' if censored else ''}; {len(new_rows)} ran in "
              f"{seconds:.1f} s ({len(new_rows) / seconds if seconds > 0 else 0:.1f}/s)")
        print(format_table(summary, definition.parameters, top=args.top))
        print(f"results: {store.csv_path}, {store.json_path}" + (f"; plot: {plot_path}" if plotted else ""))
        sys.stdout.flush()
    except BrokenPipeError:
        discard_stdout()
    if failures:
        print(f"bnc sweep: {_plural(failures, 'episode')} failed; --resume runs them again", file=sys.stderr)
        return 1
    return 0


def _check_world(args: argparse.Namespace, network, options: dict[str, str]) -> None:
    """Build the world once here so that a network or option that does not fit it is one
    error now (exit 1, as `bnc run`), not one failure per task later."""
    open_world(args.file, args.world, network, options)


def _sha256(path: str) -> str:
    try:
        return hashlib.sha256(Path(path).read_bytes()).hexdigest()
    except OSError as exc:
        raise InputError(f"cannot read `{path}`: {exc.strerror}") from None


def _plural(count: int, noun: str) -> str:
    return f"{count} {noun}{'' if count == 1 else 's'}"


def _show(value) -> str:
    from bndsl.runtime.sweep_values import format_value

    return format_value(value)

