"""`bnc experiment FILE --world WORLD --trials N [--seed S] [--workers W] --out DIR`.

The paper's comparison, for any world (`runtime.experiment` has the design,
`runtime.statistics` the statistics): N episodes, each run with the network alone and with planning, spread over
worker processes (or a Dask cluster, ``--scheduler``) with a progress bar; the table goes to
stdout, ``DIR/results.json``, ``DIR/results.csv``, ``DIR/timing.json`` and the plots to DIR.
"""

from __future__ import annotations

import argparse
import sys

from bndsl.cli.errors import InputError
from bndsl.cli.commands._load import ProgramInvalid, load_or_report
from bndsl.cli.commands._arguments import non_negative, positive
from bndsl.cli.commands._world import add_world_arguments, open_world, parse_world_options


def register(sub: argparse._SubParsersAction) -> None:
    from bndsl.cli.commands.sweep import add_execution_options

    parser = sub.add_parser("experiment", help="network alone vs with planning, paired trials (the paper's experiment)")
    parser.add_argument("file", help="the .bn program (examples/khepera.bn)")
    add_world_arguments(parser)
    parser.add_argument("--trials", type=positive, required=True, help="start poses (each runs in both conditions)")
    parser.add_argument("--seed", type=non_negative, default=0, help="experiment seed (default 0)")
    parser.add_argument("--out", required=True, metavar="DIR", help="directory for results and plots")
    parser.add_argument("--max-ticks", type=positive, default=None,
                        help="give up a trial after N ticks (default 20000)")
    parser.add_argument("--until", metavar="BEHAVIOR",
                        help="end each episode once BEHAVIOR is selected (default: the world's task, "
                             "recharge_battery for khepera, else when every goal holds)")
    parser.add_argument("--layout", help="the arena (shorthand for -W layout=LAYOUT)")
    parser.add_argument("--no-plots", action="store_true", help="write the results only")
    add_execution_options(parser)
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from bndsl.cli.commands.sweep import open_executor_from_args
    from bndsl.runtime.experiment import DEFAULT_MAX_TICKS, mean_ms_per_decision, run_experiment
    from bndsl.runtime.experiment_report import format_table, write_results
    from bndsl.runtime.worlds import world_module

    try:
        network = load_or_report(args.file)
    except ProgramInvalid:
        return 1
    options = parse_world_options(args.world_option)
    if args.layout is not None:
        options["layout"] = args.layout
    until = args.until or open_world(args.file, args.world, network, options).default_until
    if until is not None and until not in [b.name for b in network.behaviors]:
        raise InputError(f"{args.file}: the experiment measures selections until `{until}`, "
                         f"which `{network.name}` lacks")
    max_ticks = args.max_ticks or DEFAULT_MAX_TICKS
    progress = _progress(2 * args.trials)
    try:
        with open_executor_from_args(args, requires=("bndsl.runtime.experiment", world_module(args.world))) as executor:
            result = run_experiment(network, trials=args.trials, seed=args.seed, executor=executor, world=args.world,
                                    max_ticks=max_ticks, world_options=options, until=until,
                                    progress=(lambda _trial: progress.update(1)) if progress else None)
    finally:
        if progress is not None:
            progress.close()
    try:
        written = write_results(result, args.out, plots=not args.no_plots)
    except OSError as exc:
        raise InputError(f"cannot write to `{args.out}`: {exc.strerror or exc}") from None
    print(format_table(result))
    ms = mean_ms_per_decision(result)
    if ms is not None:
        print(f"planning: {ms:.1f} ms per decision on average (wall clock, see timing.json)")
    print(f"wrote {', '.join(str(p) for p in written)}")
    return 0 if not result.failures else 1


def _progress(total: int):
    """A progress bar over finished trials on stderr (only on a terminal)."""
    if not sys.stderr.isatty():
        return None
    from tqdm import tqdm

    return tqdm(total=total, unit="trial", file=sys.stderr, leave=False)
