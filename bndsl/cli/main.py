"""`bnc`, the command line: it only wires stages together.

Each subcommand lives in its own module under `bndsl.cli.commands` with a
``register(subparsers)`` function that adds its parser and sets ``func``; ``func(args)``
returns the exit status.  Exit statuses, the same for every command (README, "Exit
statuses"): 0 success, 1 the program or its input data are invalid (or a task failed), 2
the command line is wrong (unknown option, a value out of range, an unusable ``--out``),
130 on Ctrl-C and 143 on SIGTERM.  No input may produce a Python traceback: `UsageError`
and `InputError` become one-line messages.
"""

from __future__ import annotations

import argparse
import importlib
import signal
import sys
import threading

from bndsl.cli.errors import InputError, Terminated, UsageError, interrupt_status
from bndsl.cli.output import discard_stdout

COMMANDS = (
    "check",
    "graph",
    "fmt",
    "run", "plan",
    "sweep",
    "compile",
    "step",
    "experiment",
    "import_",          # `bnc import` (the module name avoids the keyword)
    "view",
)


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("bndsl")
    except PackageNotFoundError:       # run from a source tree that was never installed
        return "unknown"


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # argparse exits 2 on usage errors; keep that
        self.print_usage(sys.stderr)
        self.exit(2, f"bnc: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="bnc", description="Check, draw, run, plan with and compile behavior networks.")
    parser.add_argument("--version", action="version", version=f"bnc (bndsl) {_version()}",
                        help="print the version and exit")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for name in COMMANDS:
        importlib.import_module(f"bndsl.cli.commands.{name}").register(sub)
    return parser


def _terminate(signum: int, _frame) -> None:
    raise Terminated(signum)


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    from bndsl.cli.commands._load import ProgramInvalid

    in_main_thread = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGTERM, _terminate) if in_main_thread else None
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
    except KeyboardInterrupt as exc:
        print("bnc: interrupted", file=sys.stderr)
        return interrupt_status(exc)
    except BrokenPipeError:
        discard_stdout()
        return 0
    except OSError as exc:                    # a full disk or a device error while writing
        try:
            sys.stdout.flush()
        except OSError:                       # it was stdout: drop what is left of it
            discard_stdout()
        where = f"`{exc.filename}`" if exc.filename else "the output"
        print(f"bnc: error: cannot write {where}: {exc.strerror or exc}", file=sys.stderr)
        return 1
    finally:
        if in_main_thread:
            signal.signal(signal.SIGTERM, previous)


if __name__ == "__main__":
    sys.exit(main())
