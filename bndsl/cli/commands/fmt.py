"""`bnc fmt FILE [--check] [--write]`: canonical layout; comments and order are kept."""

from __future__ import annotations

import argparse
import sys

from bndsl.frontend import read_source
from bndsl.cli.commands._load import ProgramInvalid
from bndsl.diagnostics import render_all
from bndsl.formatter import format_program
from bndsl.parser import parse


def register(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser("fmt", help="print a .bn program in canonical layout")
    parser.add_argument("file", help="the .bn program")
    mode = parser.add_mutually_exclusive_group()
    mode.add_argument("--check", action="store_true",
                      help="print nothing; exit 1 when the file is not canonically formatted")
    mode.add_argument("--write", "-w", action="store_true", help="rewrite the file in place")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    source, diagnostics = read_source(args.file)
    if source is not None:
        program, diagnostics = parse(source, args.file)
    if diagnostics:
        print(render_all(diagnostics, args.file, source), file=sys.stderr)
        print(f"{args.file}: not formatted: it has syntax errors", file=sys.stderr)
        raise ProgramInvalid(args.file)
    formatted = format_program(program, source)
    if args.check:
        if formatted != source:
            print(f"{args.file}: would be reformatted", file=sys.stderr)
            return 1
        return 0
    if args.write:
        if formatted != source:
            with open(args.file, "w", encoding="utf-8") as handle:
                handle.write(formatted)
        return 0
    sys.stdout.write(formatted)
    return 0
