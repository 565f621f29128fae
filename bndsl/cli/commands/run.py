"""`bnc run FILE --world NAME [--plan] ...`: run a network in a world, optionally planning.

The contract: with ``--json`` the last stdout line is a JSON object with ``ticks``,
``selections``, ``sequence``, ``goals``, ``achieved``, ``stop`` and the world's measures
(``reward`` and ``env_steps`` for Gymnasium worlds), then ``world``, ``plan`` (planning on or
off), ``optimum`` (the world's shortest solution from the start: behaviors for symbolic
worlds, environment steps for MiniGrid; null when the world cannot compute one; a
symbolic world under rule ebn adds ``concurrent_optimum``, in ticks of concurrent sets),
``planning`` (trees built and their nodes; with ``--plan`` only), ``stuck`` (with
``stop: "stuck"`` for a run that went round in circles: where and which behaviors,
`runtime.livelock`) and ``world_summary`` (whatever the world reports).  The summary depends
on the program, the options and the seed only, so it is byte-identical across runs;
wall-clock figures are added under ``timing`` only when asked for (``--timing``).

Without ``--json`` the report is one line on how the run ended; ``--verbose`` lists the
selections before it (``--trace F`` writes every tick as JSON to F).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys

from bndsl import ir, rules
from bndsl.cli.errors import InputError, UsageError
from bndsl.cli.commands._arguments import (add_backend_option, add_layout_option, add_real_option, add_seed_option,
                                           output_file, port, positive, setting)
from bndsl.cli.commands._load import ProgramInvalid, load_or_report
from bndsl.cli.commands._world import add_world_arguments, open_world, parse_world_options, world_failed
from bndsl.settings import MAX_PLAN_NODES, PLAN, plan_nodes


def register(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser("run", help="run a network in a world (symbolic, khepera, gym:ENV_ID, your own), "
                                        "with or without planning",
                            description="Run a network closed-loop in a world and print a one-line summary "
                                        "(with --verbose the selections first; with --json the summary as JSON).")
    parser.add_argument("file", help="the .bn program")
    add_world_arguments(parser)
    parser.add_argument("--plan", action="store_true", help="select by the behavior search tree (default: off)")
    add_seed_option(parser, "world seed")
    parser.add_argument("--max-ticks", type=positive, default=1000, help="stop after N ticks (default 1000)")
    parser.add_argument("--until", metavar="BEHAVIOR", help="stop once BEHAVIOR has been selected "
                                                             "(default: run until the goals or --max-ticks)")
    parser.add_argument("--verbose", "-v", action="store_true",
                        help="print every selection (tick and behavior) before the summary (default: off)")
    parser.add_argument("--trace", metavar="F", type=output_file,
                        help="write the trace to F: a header line (network, world scene), then one JSON line "
                             "per tick (spec/trace.schema.json; default: no trace)")
    parser.add_argument("--terms", action="store_true",
                        help="with --trace or --view: add each tick's Δ1/Δ2/Δ3 by source (for `bnc view`'s inspector)")
    parser.add_argument("--view", action="store_true",
                        help="watch the run live in the browser viewer (served on 127.0.0.1; the address is printed)")
    parser.add_argument("--port", type=port, default=0, help="with --view: the port to serve on (default: a free one)")
    parser.add_argument("--plot", metavar="F", type=output_file,
                        help="plot the run to F (png, svg, pdf; default: no plot)")
    parser.add_argument("--json", action="store_true",
                        help="print the summary as one JSON line instead of the text report (byte-identical "
                             "across runs with the same seed; wall-clock timing only with --timing)")
    parser.add_argument("--timing", action="store_true",
                        help="add `timing` (wall-clock ms per planning decision) to the --json summary")
    add_backend_option(parser)
    add_real_option(parser)
    add_plan_overrides(parser)
    add_layout_option(parser)
    parser.set_defaults(func=run)


SCORES = ("default", "paper", "expression")
"""The leaf scores, named as in a program's `plan { score = ... }` and in every output:
``default`` (lexicographic), ``paper`` (f_goal + a_max) or ``expression`` (the program's)."""


def add_plan_overrides(parser: argparse.ArgumentParser) -> None:
    """Options that override the program's `plan` block (shared with `bnc plan`); each is
    read and bounded as the same setting in the program (`_arguments.setting`)."""
    group = parser.add_argument_group("plan overrides (default: the program's plan block, else its defaults)")
    group.add_argument("--breadth", type=setting("breadth"), metavar="N",
                       help=f"children kept per node, {PLAN['breadth'].range_text()} (default {PLAN['breadth'].default})")
    group.add_argument("--depth", type=setting("depth"), metavar="N",
                       help=f"levels of the tree, {PLAN['depth'].range_text()} (default {PLAN['depth'].default})")
    group.add_argument("--score", choices=SCORES,
                       help="leaf score: default (lexicographic: goals, path length, activation), paper "
                            "(f_goal + a_max) or expression (the program's `score = EXPR`)")
    group.add_argument("--execute", choices=("sequence", "first"),
                       help="run the whole planned path, or only its first step before replanning (default sequence)")
    group.add_argument("--no-transpositions", action="store_true",
                       help="expand states reached twice in one tree again (default: once)")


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
    elif args.score == "expression" and (plan.score is None or isinstance(plan.score, str)):
        raise UsageError(f"--score expression: `{network.name}` has no `score = EXPR` in its plan block")
    if getattr(args, "execute", None) is not None:
        changes["execute"] = args.execute
    if args.no_transpositions:
        changes["transpositions"] = False
    plan = dataclasses.replace(plan, **changes)
    if plan_nodes(plan.breadth, plan.depth) > MAX_PLAN_NODES:
        raise UsageError(f"a search tree of breadth {plan.breadth} and depth {plan.depth} has "
                         f"{plan_nodes(plan.breadth, plan.depth):,} nodes; at most {MAX_PLAN_NODES:,} "
                         "(lower --depth or --breadth)")
    return plan


def world_options(args: argparse.Namespace) -> dict[str, str]:
    """``-W KEY=VALUE`` options with ``--layout`` folded in."""
    options = parse_world_options(args.world_option)
    if getattr(args, "layout", None) is not None:
        options["layout"] = args.layout
    return options


def make_interpreter(network: ir.Network, backend: str, real: str | None = None):
    """The interpreter of ``backend``: ``py``, or ``c`` (its ticks and `do` blocks computed
    by the compiled network, `runtime.c_backend.CBackend`), so runs, planning included,
    drive either."""
    from bndsl.runtime.interpreter import Interpreter

    if backend == "py":
        try:
            return Interpreter(network, real=real)
        except ValueError as exc:    # a rule that runs in double only (ebn) under --real float
            raise UsageError(str(exc)) from None
    try:
        from bndsl.runtime import c_backend
    except ImportError as exc:
        raise InputError(f"backend `{backend}` is not available: {exc}") from None
    if not c_backend.available():
        raise InputError(f"backend `{backend}` is not available: {c_backend.unavailable_reason()}")
    try:
        return Interpreter(network, backend="c", real=real)
    except ValueError as exc:        # no engine of this backend for the network's rule (ebn), or its precision
        raise UsageError(str(exc)) from None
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
    world = open_world(args.file, args.world, network, world_options(args))
    from bndsl.runtime.runner import WorldFailure, run as run_network
    from bndsl.runtime.worlds import WorldError

    interpreter = make_interpreter(network, args.backend, args.real)
    plan = plan_settings(network, args)
    trace, live = _trace(args, network, interpreter, world, plan)
    progress = _progress(args.max_ticks)
    pictures = None
    if args.plot:
        from bndsl.runtime.plots import RunPictures

        pictures = RunPictures(network, world)

    def on_tick(result) -> None:
        if trace is not None:
            trace.on_tick(result)
        if pictures is not None:
            pictures.tick(result)
        if progress is not None:
            progress.update(1)

    try:
        record = run_network(network, world, interpreter=interpreter, plan=plan,
                             planning=args.plan, seed=args.seed, max_ticks=args.max_ticks, until=until,
                             on_tick=on_tick, on_tree=trace.on_tree if trace is not None and args.plan else None)
        summary = summary_json(network, args, world, record, interpreter)
        if args.plot:
            _plot(args.plot, network, world, record, pictures)
    except (WorldFailure, WorldError) as exc:
        raise world_failed(exc, args.debug) from None
    except KeyboardInterrupt:
        if live is not None:
            live.close()
        raise
    finally:
        if trace is not None:
            trace.close()
        if progress is not None:
            progress.close()
    if args.json:
        print(json.dumps(summary))
    else:
        print(describe(network, record, summary, verbose=args.verbose))
    if live is not None:
        sys.stdout.flush()
        live.serve_until_interrupted()
    return 0


def summary_json(network, args, world, record, interpreter) -> dict:
    """The run record's JSON with the command's own keys: ``world``, ``plan`` and the
    world's ``optimum`` (null when the world cannot compute one)."""
    summary = record.as_json()
    world_summary = summary.pop("world_summary")
    planning = summary.pop("planning", None)
    summary.update({"world": args.world, "plan": bool(args.plan)})
    summary.update(world.optimum() or {"optimum": None})
    timing = {}
    if planning is not None:
        timing = {key: planning.pop(key) for key in TIMING_KEYS if key in planning}
        summary["planning"] = planning
    summary["world_summary"] = world_summary
    if getattr(args, "timing", False):
        summary["timing"] = timing
    return summary


TIMING_KEYS = ("ms_per_decision", "ms_max")
"""Wall-clock figures of planning: kept out of the reproducible summary (``--timing``)."""


def describe(network: ir.Network, record, summary: dict, verbose: bool = False) -> str:
    """The human-readable report: one line on how the run ended (after the selections,
    numbered, with ``verbose``; under rule ebn each with the tick's whole running set)."""
    steps = record.sequence if record.running is None else [" + ".join(names) for names in record.running]
    lines = [f"{i + 1:4d}  {step}" for i, step in enumerate(steps)] if verbose else []
    verdict = "achieved" if record.achieved else "not achieved"
    line = f"{network.name}: {verdict} ({record.stop}) after {record.ticks} ticks, {record.selections} selections"
    steps = summary.get("env_steps")                # a Gymnasium world counts its optimum in actions
    if steps is not None:
        line += f", {steps} environment steps"
    if summary.get("optimum") is not None:
        line += f"; shortest possible: {summary['optimum']}" + (" environment steps" if steps is not None else "")
    elif "optimum_unknown" in summary:
        line += f"; shortest possible {summary['optimum_unknown']}"
    if summary.get("concurrent_optimum") is not None:
        line += f"; fewest ticks with concurrent sets: {summary['concurrent_optimum']}"
    elif "concurrent_optimum_unknown" in summary:
        line += f"; fewest ticks with concurrent sets {summary['concurrent_optimum_unknown']}"
    if "planning" in summary:
        p = summary["planning"]
        line += f"; {p['decisions']} plans, {p['nodes_per_decision']} nodes per plan"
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


def _trace(args, network, interpreter, world, plan):
    """The run's `RunTrace` (to the --trace file, the live viewer, or both) and the live
    viewer's server (None without --view)."""
    if not args.trace and not args.view:
        if args.terms:
            raise UsageError("--terms needs --trace or --view")
        return None, None
    if args.terms and rules.is_ebn(getattr(interpreter, "rule", None)):
        raise UsageError("--terms explains a tick by its Δ1, Δ2 and Δ3 terms; rule `ebn` has none "
                         "(its activation is a sum of per-goal maxima): leave --terms out")
    from bndsl.runtime.trace import JsonLinesSink
    from bndsl.runtime.trace_run import RunTrace, run_settings

    sinks, files = [], []
    if args.trace:
        files.append(_open(args.trace))
        sinks.append(JsonLinesSink(files[-1]))
    live = None
    if args.view:
        from bndsl.runtime.viewer.live import LiveViewer

        try:
            live = LiveViewer(port=args.port)
        except OSError as exc:
            raise InputError(f"--view: cannot serve on 127.0.0.1:{args.port}: {exc.strerror or exc}") from None
        sinks.append(live)
        print(f"viewer: {live.url}", file=sys.stderr, flush=True)
    run = run_settings(args.world, args.seed, plan if args.plan else None, args.max_ticks, args.until,
                       world_options(args), backend=args.backend, rule=getattr(interpreter, "rule", None),
                       **({"real": args.real} if args.real != "double" else {}))
    trace = RunTrace(_Tee(sinks, files), network, interpreter, world, args.world, command="run", run=run,
                     terms=args.terms, plan=plan if args.plan else None)
    return trace, live


class _Tee:
    """One trace to several sinks; `close` closes the files (the live viewer stays up)."""

    def __init__(self, sinks, files):
        self.sinks = sinks
        self.files = files

    def write(self, record) -> None:
        for sink in self.sinks:
            sink.write(record)

    def flush(self) -> None:
        for sink in self.sinks:
            sink.flush()

    def close(self) -> None:
        for stream in self.files:
            stream.close()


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

