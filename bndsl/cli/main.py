"""`bnc`, the command line: it only wires stages together.

Each subcommand lives in its own module under `bndsl.cli.commands` with a
``register(subparsers)`` function that adds its parser and sets ``func``; ``func(args)``
returns the exit status.  Exit statuses (DESIGN.md section 4): 0 success, 1 the program
or its inputs are invalid, 2 usage errors.  No input may produce a Python traceback:
`UsageError` and `InputError` become one-line messages.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from bndsl.cli.errors import InputError, UsageError

COMMANDS = (
    "check",
    "graph",
    "fmt",
    "run", "plan",
    "sweep",
    "compile",
    "step",
    "experiment",
)




class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # argparse exits 2 on usage errors; keep that
        self.print_usage(sys.stderr)
        self.exit(2, f"bnc: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="bnc", description="Check, draw, run, plan with and compile behavior networks.")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for name in COMMANDS:
        importlib.import_module(f"bndsl.cli.commands.{name}").register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    from bndsl.cli.commands._load import ProgramInvalid

    try:
        return int(args.func(args) or 0)
    except ProgramInvalid:
        return 1
    except UsageError as exc:
        print(f"bnc: error: {exc}", file=sys.stderr)
        return 2
    except InputError as exc:
        print(f"bnc: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("bnc: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 0


if __name__ == "__main__":
    sys.exit(main())
