"""`bnc fmt FILE... [--check | --write | --diff] [--width N]`: canonical layout; comments and
order are kept, lines wrapped at N characters (`bndsl.formatter` has the rules).

With one file and no mode the formatted text goes to stdout.  ``--check`` prints one line
per file that would change (exit 1 if any would), ``--diff`` prints a unified diff of
the changes (exit 1 if any), ``--write`` rewrites the files that change.  Several files
(a shell glob) need one of these modes, since their texts would run together on stdout.
"""

from __future__ import annotations

import argparse
import difflib
import sys

from bndsl.frontend import read_source
from bndsl.cli.commands._load import ProgramInvalid
from bndsl.cli.errors import InputError, UsageError
from bndsl.diagnostics import render_all
from bndsl.formatter import DEFAULT_WIDTH, format_program
from bndsl.parser import parse


def register(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser("fmt", help="print .bn programs in canonical layout (or check, diff, rewrite them)")
    parser.add_argument("files", nargs="+", metavar="FILE", help="the .bn programs (one or more)")
    mode = parser.add_mutually_exclusive_group()
    mode.add_argument("--check", action="store_true",
                      help="do not print the programs; name each file that is not canonically formatted "
                           "and exit 1 if any is not")
    mode.add_argument("--diff", action="store_true",
                      help="print a unified diff of what formatting would change; exit 1 if anything would")
    mode.add_argument("--write", "-w", action="store_true", help="rewrite the files in place")
    parser.add_argument("--width", type=line_width, default=DEFAULT_WIDTH, metavar="N",
                        help=f"wrap lines longer than N characters at their operators (default {DEFAULT_WIDTH})")
    parser.set_defaults(func=run)


def line_width(text: str) -> int:
    """A line width from 20 to 1000 characters."""
    from bndsl.cli.commands._arguments import bounded

    return bounded(text, 20, 1000, "a line width from 20 to 1000")


def run(args: argparse.Namespace) -> int:
    if len(args.files) > 1 and not (args.check or args.diff or args.write):
        raise UsageError("fmt: several files need --check, --diff or --write")
    changed = invalid = 0
    for path in args.files:
        try:
            original, formatted = _format(path, args.width)
        except ProgramInvalid:
            invalid += 1
            continue
        if formatted == original:
            continue
        changed += 1
        if args.check:
            print(f"{path}: would be reformatted", file=sys.stderr)
        elif args.diff:
            sys.stdout.writelines(difflib.unified_diff(original.splitlines(keepends=True),
                                                       formatted.splitlines(keepends=True),
                                                       f"{path} (as written)", f"{path} (formatted)"))
        elif args.write:
            try:
                with open(path, "w", encoding="utf-8") as handle:
                    handle.write(formatted)
            except OSError as exc:
                raise InputError(f"cannot write `{path}`: {exc.strerror or exc}") from None
    if not (args.check or args.diff or args.write):
        if not invalid:
            sys.stdout.write(formatted)
    if invalid:
        return 1
    return 1 if changed and (args.check or args.diff) else 0


def _format(path: str, width: int) -> tuple[str, str]:
    """(the text of ``path``, its canonical form); ProgramInvalid after printing why not."""
    source, diagnostics = read_source(path)
    if source is None:
        print(render_all(diagnostics, path, source), file=sys.stderr)
        raise ProgramInvalid(path)
    program, diagnostics = parse(source, path)
    if diagnostics:
        print(render_all(diagnostics, path, source), file=sys.stderr)
        print(f"{path}: not formatted: it has syntax errors", file=sys.stderr)
        raise ProgramInvalid(path)
    return source, format_program(program, source, width)
