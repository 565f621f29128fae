"""`bnc experiment FILE --world WORLD --trials N [--seed S] [--workers W] --out DIR`.

The paper's comparison, for any world (`runtime.experiment` has the design,
`runtime.statistics` the statistics): N episodes, each run with the network alone and with planning, spread over
worker processes (or a Dask cluster, ``--scheduler``) with a progress bar; the table goes to
stdout, ``DIR/results.json``, ``DIR/results.csv``, ``DIR/timing.json`` and the plots to DIR.
``--scenario NAME`` applies the world options of one of the world's named comparisons (its
``scenarios``; Khepera's ``local`` starts near the light).  ``--layouts L1,L2,...`` runs the
experiment once per layout into ``DIR/LAYOUT``, then writes a table over the layouts
(``DIR/layouts.csv``, also printed) and ``DIR/layouts.png`` (`runtime.worlds.khepera_rooms`).
"""

from __future__ import annotations

import argparse
import sys

from pathlib import Path

from bndsl.cli.errors import InputError, UsageError
from bndsl.cli.commands._load import ProgramInvalid, load_or_report
from bndsl.cli.commands._arguments import (add_layout_option, add_out_option, add_real_option, add_seed_option,
                                           positive)
from bndsl.cli.commands._world import add_world_arguments, open_world


def register(sub: argparse._SubParsersAction) -> None:
    from bndsl.cli.commands.sweep import add_execution_options

    parser = sub.add_parser("experiment", help="network alone vs with planning, paired trials (the paper's experiment)")
    parser.add_argument("file", help="the .bn program (examples/khepera.bn)")
    add_world_arguments(parser)
    parser.add_argument("--trials", type=positive, required=True, help="start poses (each runs in both conditions)")
    add_seed_option(parser, "experiment seed")
    add_out_option(parser, "results and plots")
    parser.add_argument("--max-ticks", type=positive, default=None,
                        help="give up a trial after N ticks (default 20000)")
    parser.add_argument("--until", metavar="BEHAVIOR",
                        help="end each episode once BEHAVIOR is selected (default: the world's task, "
                             "recharge_battery for khepera, else when every goal holds)")
    add_layout_option(parser)
    parser.add_argument("--layouts", metavar="L1,L2,...",
                        help="run the experiment on each layout (into DIR/LAYOUT) and write a table and "
                             "DIR/layouts.png of the ratio per layout; -W density applies to the random ones")
    parser.add_argument("--scenario", metavar="NAME",
                        help="one of the world's named comparisons, e.g. khepera's local (start 250-750 mm "
                             "from the lamp: the paper's local comparison)")
    parser.add_argument("--no-plots", action="store_true", help="write the results only (default: results and plots)")
    parser.add_argument("--versus", metavar="FILE2",
                        help="compare FILE with a second program for the same world instead, both without "
                             "planning (selections, ticks, collisions, and under rule ebn the behaviors that ran; "
                             "runtime/experiment_versus.py)")
    add_real_option(parser)
    add_execution_options(parser)
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from bndsl.cli.commands.run import world_options

    try:
        network = load_or_report(args.file)
    except ProgramInvalid:
        return 1
    if args.layout is not None and args.layouts is not None:
        raise UsageError("give --layout or --layouts, not both")
    if args.real not in (None, "double"):
        from bndsl.runtime.backends import check_engine

        if args.versus is not None:
            raise UsageError(f"--versus compares the two programs in double precision only (no --real {args.real})")
        try:
            check_engine("py", None, network.params.rule, args.real)
        except ValueError as exc:
            raise UsageError(str(exc)) from None
    options = world_options(args)
    layouts = None if args.layouts is None else [name.strip() for name in args.layouts.split(",")]
    if layouts is not None and "" in layouts:
        raise UsageError(f"--layouts expects LAYOUT,LAYOUT,..., got `{args.layouts}`")
    from bndsl.runtime.worlds.khepera_rooms import options_for

    world = open_world(args.file, args.world, network, options if layouts is None else options_for(options, layouts[0]))
    if args.scenario is not None:
        scenarios = getattr(world, "scenarios", None) or {}
        if args.scenario not in scenarios:
            known = ", ".join(scenarios) or "none"
            raise UsageError(f"--scenario: world `{args.world}` has no scenario `{args.scenario}` (known: {known})")
        options.update(scenarios[args.scenario])
    until = args.until or world.default_until
    if until is not None and until not in [b.name for b in network.behaviors]:
        raise InputError(f"{args.file}: the experiment measures selections until `{until}`, "
                         f"which `{network.name}` lacks")
    if args.versus is not None:
        return _versus(args, network, options, until, layouts)
    if layouts is None:
        open_world(args.file, args.world, network, options)      # the scenario's options fit too
        return _experiment(args, network, options, until, Path(args.out))
    from bndsl.runtime.worlds.khepera_rooms import directory_name, format_rows, summarize_directories, write_summary

    for layout in layouts:                    # every layout's options are checked before the first trial
        open_world(args.file, args.world, network, options_for(options, layout))
    status, directories = 0, []
    for layout in layouts:
        print(f"== layout {layout}")
        directories.append(Path(args.out) / directory_name(layout))
        status = max(status, _experiment(args, network, options_for(options, layout), until, directories[-1]))
    rows = summarize_directories(directories)
    try:
        written = write_summary(rows, args.out, plots=not args.no_plots)
    except OSError as exc:
        raise InputError(f"cannot write to `{args.out}`: {exc.strerror or exc}") from None
    print(f"== {len(layouts)} layouts (recharged and medians: network alone / with planning)")
    print(format_rows(rows))
    print(f"wrote {', '.join(str(p) for p in written)}")
    return status


def _experiment(args: argparse.Namespace, network, options: dict[str, str], until: str | None, out: Path) -> int:
    """One paired experiment with the world ``options``, written to ``out`` and printed."""
    from bndsl.cli.commands.sweep import open_executor_from_args
    from bndsl.runtime.experiment import DEFAULT_MAX_TICKS, mean_ms_per_decision, run_experiment
    from bndsl.runtime.experiment_report import format_table, write_results
    from bndsl.runtime.worlds import world_module

    max_ticks = args.max_ticks or DEFAULT_MAX_TICKS
    progress = _progress(2 * args.trials)
    try:
        with open_executor_from_args(args, requires=("bndsl.runtime.experiment", world_module(args.world))) as executor:
            result = run_experiment(network, trials=args.trials, seed=args.seed, executor=executor, world=args.world,
                                    max_ticks=max_ticks, world_options=options, until=until, real=args.real,
                                    progress=(lambda _trial: progress.update(1)) if progress else None)
    finally:
        if progress is not None:
            progress.close()
    try:
        written = write_results(result, out, plots=not args.no_plots)
    except OSError as exc:
        raise InputError(f"cannot write to `{out}`: {exc.strerror or exc}") from None
    print(format_table(result))
    ms = mean_ms_per_decision(result)
    if ms is not None:
        print(f"planning: {ms:.1f} ms per decision on average (wall clock, see timing.json)")
    print(f"wrote {', '.join(str(p) for p in written)}")
    return 0 if not result.failures else 1


def _versus(args: argparse.Namespace, network, options: dict[str, str], until: str | None, layouts) -> int:
    """`--versus FILE2`: the two programs on the same paired trials, printed and written."""
    from bndsl.cli.commands.sweep import open_executor_from_args
    from bndsl.runtime.experiment import DEFAULT_MAX_TICKS
    from bndsl.runtime.experiment_versus import format_versus, run_versus, write_versus
    from bndsl.runtime.worlds import world_module

    if layouts is not None:
        raise UsageError("--versus runs one layout: give --layout, not --layouts")
    try:
        second = load_or_report(args.versus)
    except ProgramInvalid:
        return 1
    if second.name == network.name:
        raise UsageError(f"--versus: both programs are network `{network.name}`; their names tell the arms apart")
    if until is not None and until not in [b.name for b in second.behaviors]:
        raise InputError(f"{args.versus}: the experiment measures selections until `{until}`, "
                         f"which `{second.name}` lacks")
    open_world(args.versus, args.world, second, options)
    progress = _progress(2 * args.trials)
    try:
        with open_executor_from_args(args, requires=("bndsl.runtime.experiment_versus",
                                                     world_module(args.world))) as executor:
            result = run_versus((network, second), trials=args.trials, seed=args.seed, executor=executor,
                                world=args.world, max_ticks=args.max_ticks or DEFAULT_MAX_TICKS,
                                world_options=options, until=until,
                                progress=(lambda _trial: progress.update(1)) if progress else None)
    finally:
        if progress is not None:
            progress.close()
    try:
        written = write_versus(result, args.out)
    except OSError as exc:
        raise InputError(f"cannot write to `{args.out}`: {exc.strerror or exc}") from None
    print(format_versus(result))
    print(f"wrote {', '.join(str(p) for p in written)}")
    return 0 if not result["failures"] else 1


def _progress(total: int):
    """A progress bar over finished trials on stderr (only on a terminal)."""
    if not sys.stderr.isatty():
        return None
    from tqdm import tqdm

    return tqdm(total=total, unit="trial", file=sys.stderr, leave=False)
