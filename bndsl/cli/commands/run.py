"""`bnc run FILE --world NAME [--plan] ...`: run a network in a world, optionally planning.

The contract (DESIGN.md section 4): with ``--json`` the last stdout line is a JSON object
with ``ticks``, ``selections``, ``sequence``, ``goals``, ``achieved`` and ``stop``.  This
command adds ``world``, ``plan`` (planning on or off), ``optimum`` (the length of the
shortest behavior sequence reaching every goal, by breadth-first search, for symbolic
worlds; null elsewhere or when none exists), ``planning`` (trees built, nodes, ms per
decision; with ``--plan`` only), ``stuck`` (with ``stop: "stuck"`` for a run that went
round in circles: where and which behaviors, `runtime.livelock`) and ``world_summary``
(whatever the world reports).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys

from bndsl import ir
from bndsl.cli.errors import InputError, UsageError
from bndsl.cli.commands._arguments import positive
from bndsl.cli.commands._load import ProgramInvalid, load_or_report
from bndsl.cli.commands._world import add_world_arguments, open_world, parse_world_options, world_failed


def register(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser("run", help="run a network in a world (symbolic, khepera, gym:ENV_ID, your own), "
                                        "with or without planning")
    parser.add_argument("file", help="the .bn program")
    add_world_arguments(parser)
    parser.add_argument("--plan", action="store_true", help="select by the behavior search tree")
    parser.add_argument("--seed", type=int, default=0, help="world seed (default 0)")
    parser.add_argument("--max-ticks", type=positive, default=1000, help="stop after N ticks (default 1000)")
    parser.add_argument("--until", metavar="BEHAVIOR", help="stop once BEHAVIOR has been selected")
    parser.add_argument("--trace", metavar="F", help="write one JSON line per tick to F")
    parser.add_argument("--plot", metavar="F", help="plot the run to F (png, svg, pdf)")
    parser.add_argument("--json", action="store_true", help="end with a one-line JSON summary")
    parser.add_argument("--backend", choices=("py", "c"), default="py", help="interpreter backend (default py)")
    add_plan_overrides(parser)
    parser.add_argument("--layout", help="the world's layout (shorthand for -W layout=LAYOUT)")
    parser.set_defaults(func=run)


def add_plan_overrides(parser: argparse.ArgumentParser) -> None:
    """Options that override the program's `plan` block (shared with `bnc plan`)."""
    group = parser.add_argument_group("plan overrides (default: the program's plan block)")
    group.add_argument("--breadth", type=positive, help="children kept per node")
    group.add_argument("--depth", type=positive, help="levels of the tree")
    group.add_argument("--score", choices=("default", "paper", "program"),
                       help="leaf score: lexicographic default, the paper's f_goal + a_max, or the program's")
    group.add_argument("--execute", choices=("sequence", "first"), help="run the whole path or only its first step")
    group.add_argument("--no-transpositions", action="store_true", help="expand repeated states again")


def plan_settings(network: ir.Network, args: argparse.Namespace) -> ir.Plan:
    """The program's plan block with the command-line overrides applied."""
    plan = network.plan or ir.Plan()
    changes: dict = {}
    if args.breadth is not None:
        changes["breadth"] = args.breadth
    if args.depth is not None:
        changes["depth"] = args.depth
    if args.score == "default":
        changes["score"] = None
    elif args.score == "paper":
        changes["score"] = "paper"
    if getattr(args, "execute", None) is not None:
        changes["execute"] = args.execute
    if args.no_transpositions:
        changes["transpositions"] = False
    return dataclasses.replace(plan, **changes)


def make_interpreter(network: ir.Network, backend: str):
    """The interpreter of ``backend``: ``py``, or ``c`` (`runtime.c_backend.CInterpreter`, the
    same interface with the tick computed by the compiled network), so runs, planning
    included, drive either."""
    from bndsl.runtime.interpreter import Interpreter

    if backend == "py":
        return Interpreter(network)
    try:
        from bndsl.runtime import c_backend
    except ImportError as exc:
        raise InputError(f"backend `{backend}` is not available: {exc}") from None
    if not c_backend.available():
        raise InputError(f"backend `{backend}` is not available: {c_backend.unavailable_reason()}")
    try:
        return c_backend.CInterpreter(network)
    except (RuntimeError, OSError) as exc:
        raise InputError(f"backend `{backend}`: {exc}") from None


def run(args: argparse.Namespace) -> int:
    try:
        network = load_or_report(args.file)
    except ProgramInvalid:
        return 1
    until = None
    if args.until is not None:
        names = [b.name for b in network.behaviors]
        if args.until not in names:
            raise UsageError(f"--until: no behavior `{args.until}` in `{network.name}` (behaviors: {', '.join(names)})")
        until = names.index(args.until)
    options = parse_world_options(args.world_option)
    if args.layout is not None:
        options["layout"] = args.layout
    world = open_world(args.file, args.world, network, options)
    from bndsl.runtime.runner import WorldFailure, run as run_network
    from bndsl.runtime.worlds import WorldError
    from bndsl.runtime.trace import format_record, trace_record

    interpreter = make_interpreter(network, args.backend)
    trace = _open(args.trace) if args.trace else None
    progress = _progress(args.max_ticks)
    pictures = None
    if args.plot:
        from bndsl.runtime.plots import RunPictures

        pictures = RunPictures(network, world)

    def on_tick(result) -> None:
        if trace is not None:
            trace.write(format_record(trace_record(interpreter, result)) + "\n")
        if pictures is not None:
            pictures.tick(result)
        if progress is not None:
            progress.update(1)

    try:
        record = run_network(network, world, interpreter=interpreter, plan=plan_settings(network, args),
                             planning=args.plan, seed=args.seed, max_ticks=args.max_ticks, until=until,
                             on_tick=on_tick)
    except (WorldFailure, WorldError) as exc:
        raise world_failed(exc, args.debug) from None
    finally:
        if trace is not None:
            trace.close()
        if progress is not None:
            progress.close()
    summary = summary_json(network, args, world, record, interpreter)
    if args.plot:
        _plot(args.plot, network, world, record, pictures)
    if not args.json:
        print(describe(network, record, summary))
    else:
        print(json.dumps(summary))
    return 0


def summary_json(network, args, world, record, interpreter) -> dict:
    """The run record's JSON with the command's own keys: ``world``, ``plan`` and the
    world's ``optimum`` (null when the world cannot compute one)."""
    summary = record.as_json()
    world_summary = summary.pop("world_summary")
    planning = summary.pop("planning", None)
    summary.update({"world": args.world, "plan": bool(args.plan)})
    summary.update(world.optimum() or {"optimum": None})
    if planning is not None:
        summary["planning"] = planning
    summary["world_summary"] = world_summary
    return summary


def describe(network: ir.Network, record, summary: dict) -> str:
    """The human-readable report: the selections, then one line on how it ended."""
    lines = [f"{i + 1:4d}  {name}" for i, name in enumerate(record.sequence)]
    verdict = "achieved" if record.achieved else "not achieved"
    line = f"{network.name}: {verdict} ({record.stop}) after {record.ticks} ticks, {record.selections} selections"
    if summary.get("optimum") is not None:
        line += f"; shortest possible: {summary['optimum']}"
    if "planning" in summary:
        p = summary["planning"]
        line += f"; {p['decisions']} plans, {p['nodes_per_decision']} nodes and {p['ms_per_decision']} ms per plan"
    lines.append(line)
    if record.stuck is not None:
        lines.append(f"{network.name}: {record.stuck.describe()}")
    return "\n".join(lines)


def _plot(path: str, network, world, record, pictures) -> None:
    """`runtime.plots.plot_run` draws the run (Figures 6-9 of the paper for Khepera)."""
    from bndsl.runtime.plots import plot_run

    try:
        plot_run(path, network, world, record, pictures=pictures)
    except (OSError, ValueError) as exc:
        raise InputError(f"cannot plot to `{path}`: {exc}") from None


def _open(path: str):
    try:
        return open(path, "w", encoding="utf-8")
    except OSError as exc:
        raise InputError(f"cannot write `{path}`: {exc.strerror}") from None


def _progress(total: int):
    """A progress bar on stderr that appears only when a run lasts over a second."""
    if not sys.stderr.isatty():
        return None
    from tqdm import tqdm

    return tqdm(total=total, unit="tick", file=sys.stderr, delay=1.0, leave=False)

