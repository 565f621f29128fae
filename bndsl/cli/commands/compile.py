"""`bnc compile FILE -o DIR [--main] [--no-plan] [--rule R] [--report]`: the network as C99.

Writes ``DIR/NAME.h`` and ``DIR/NAME.c`` (and with ``--main`` ``DIR/main.c``, a driver
printing the trace lines of `bnc step`); `spec/c_backend.md` documents the generated API.
``--report`` prints the exact RAM (caller-owned structs) and ROM (tables) the network needs.
"""

from __future__ import annotations

import argparse
import sys

from bndsl import codegen
from bndsl.cli.errors import InputError
from bndsl.codegen.report import render
from bndsl.cli.commands._load import ProgramInvalid, load_or_report


def register(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser("compile", help="compile a .bn network to standalone C99 (no heap)")
    parser.add_argument("file", help="the .bn program")
    parser.add_argument("-o", "--output", metavar="DIR", help="directory for NAME.h and NAME.c")
    parser.add_argument("--main", action="store_true", help="also write main.c, a `bnc step`-compatible driver")
    parser.add_argument("--no-plan", action="store_true", help="leave the behavior search tree out")
    parser.add_argument("--rule", choices=("mkc", "maes89"), help="override the program's spreading rules")
    parser.add_argument("--report", action="store_true", help="print the RAM and table sizes")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if not args.output and not args.report:
        raise InputError("nothing to do: give -o DIR (and/or --report)")
    try:
        network = load_or_report(args.file)
    except ProgramInvalid:
        return 1
    generated = codegen.generate(network, main=args.main, plan=not args.no_plan, rule=args.rule)
    if args.output:
        try:
            written = generated.write(args.output)
        except OSError as exc:
            raise InputError(f"cannot write to `{args.output}`: {exc.strerror or exc}") from None
        for path in written:
            print(f"wrote {path}", file=sys.stderr)
    if args.report:
        print(render(generated.context))
    return 0
