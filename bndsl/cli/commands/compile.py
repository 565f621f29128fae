"""`bnc compile FILE -o DIR [--main] [--no-plan] [--rule R] [--report] [--target T] [--real R]`: C99.

Writes ``DIR/NAME.h`` and ``DIR/NAME.c`` (and with ``--main`` ``DIR/main.c``, a driver
printing the trace lines of `bnc step`); `spec/c_backend.md` documents the generated API.
``--target cortex-m`` adds a bare-metal harness running the network over the records of
``--inputs IN.jsonl`` compiled in, its start-up code and linker script.
``--report`` prints the exact RAM (caller-owned structs) and ROM (tables) the network needs.
"""

from __future__ import annotations

import argparse
import sys

from bndsl import codegen, rules
from bndsl.cli.commands._arguments import add_real_option, output_directory
from bndsl.cli.errors import InputError, UsageError
from bndsl.codegen import cortex_m
from bndsl.codegen.report import render
from bndsl.cli.commands._load import ProgramInvalid, load_or_report


def register(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser("compile", help="compile a .bn network to standalone C99 (no heap)")
    parser.add_argument("file", help="the .bn program")
    parser.add_argument("-o", "--output", metavar="DIR", type=output_directory,
                        help="directory for NAME.h and NAME.c (created if missing; an existing file is an error)")
    parser.add_argument("--main", action="store_true", help="also write main.c, a `bnc step`-compatible driver")
    parser.add_argument("--no-plan", action="store_true", help="leave the behavior search tree out (default: in)")
    parser.add_argument("--rule", choices=rules.NAMES,
                        help="override the program's spreading rules (default: the program's)")
    parser.add_argument("--report", action="store_true", help="print the RAM and table sizes")
    parser.add_argument("--target", choices=("host", "cortex-m"), default="host",
                        help="host (default) or cortex-m: also harness.c, cortex_m_startup.c and cortex_m.ld, "
                             "a bare-metal program printing the trace through semihosting")
    parser.add_argument("--inputs", metavar="IN.jsonl",
                        help="with --target cortex-m: the records the harness runs (default: one tick of zeros)")
    add_real_option(parser)
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if args.output is None and not args.report:
        raise UsageError("nothing to do: give -o DIR (and/or --report)")
    if args.inputs and args.target != "cortex-m":
        raise UsageError("--inputs is the harness's input table: it needs --target cortex-m")
    try:
        network = load_or_report(args.file)
    except ProgramInvalid:
        return 1
    try:
        rules.check_override(network.params.rule, args.rule)
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    spec = rules.get(args.rule or network.params.rule)
    if rules.is_ebn(spec.name) and "general" not in spec.engines:
        raise UsageError(f"the C backend has no engine for rule `{spec.name}`")
    if rules.is_ebn(spec.name) and args.real not in (None, "double"):
        raise UsageError(f"rule `{spec.name}` runs in double only (no --real {args.real})")
    harness = None
    if args.target == "cortex-m":
        harness = _harness_table(network, args.inputs)
    generated = codegen.generate(network, main=args.main, plan=not args.no_plan, rule=args.rule,
                                 harness=harness, real=args.real)
    if args.output is not None:
        try:
            written = generated.write(args.output)
        except OSError as exc:
            raise InputError(f"cannot write to `{args.output}`: {exc.strerror or exc}") from None
        for path in written:
            print(f"wrote {path}", file=sys.stderr)
    if args.report:
        print(render(generated.context))
    return 0


def _harness_table(network, inputs: str | None) -> cortex_m.InputTable:
    """The harness's inputs: the records of ``inputs``, checked as `bnc step` checks them."""
    from bndsl.cli.commands.step import read_inputs
    from bndsl.runtime.bare_metal import input_rows
    from bndsl.runtime.interpreter import Interpreter

    records = list(read_inputs(inputs, Interpreter(network))) if inputs else []
    return cortex_m.input_table(network, input_rows(network, records))
