"""`bnc check FILE... [--format text|json] [--max-errors N]`: report every diagnostic; exit 1 on any error.

Several files (or a shell glob) are checked one after the other; the exit status is 1 when
any of them has an error.  With ``--format json`` one file prints one object, several
print a JSON array of those objects, in the order given.
"""

from __future__ import annotations

import argparse
import json
import sys

from bndsl.frontend import check_file
from bndsl.diagnostics import MAX_SHOWN, render_all


def register(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser("check", help="check .bn programs and report every problem")
    parser.add_argument("files", nargs="+", metavar="FILE", help="the .bn programs (one or more)")
    parser.add_argument("--format", choices=("text", "json"), default="text",
                        help="text (gcc-style, default) or json (for editors and CI)")
    parser.add_argument("--quiet", "-q", action="store_true", help="print no summary line (default: one per file)")
    parser.add_argument("--max-errors", type=_count_option, default=MAX_SHOWN, metavar="N",
                        help=f"print at most N diagnostics, then how many more there are "
                             f"(default {MAX_SHOWN}; 0 prints all; --format json always lists all)")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    reports = []
    failed = False
    for path in args.files:
        network, diagnostics, source = check_file(path)
        errors = sum(d.is_error for d in diagnostics)
        warnings = len(diagnostics) - errors
        failed |= errors > 0
        if args.format == "json":
            reports.append({
                "file": path,
                "valid": errors == 0,
                "errors": errors,
                "warnings": warnings,
                "diagnostics": [d.to_json(path) for d in diagnostics],
            })
            continue
        if diagnostics:
            print(render_all(diagnostics, path, source, args.max_errors), file=sys.stderr)
        if not args.quiet:
            print(summary(path, network, errors, warnings), file=sys.stderr if errors else sys.stdout)
    if args.format == "json":
        print(json.dumps(reports[0] if len(reports) == 1 else reports, indent=2))
    return 1 if failed else 0


def _count_option(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = -1
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 0, not `{text}`")
    return value


def _count(n: int, noun: str) -> str:
    return f"{n} {noun}{'s' if n != 1 else ''}"


def summary(filename: str, network, errors: int, warnings: int) -> str:
    if network is None:
        return f"{filename}: {_count(errors, 'error')}, {_count(warnings, 'warning')}"
    return (f"{filename}: network `{network.name}` is valid: {_count(len(network.behaviors), 'behavior')}, "
            f"{_count(len(network.sensors), 'sensor')}, {_count(len(network.goals), 'goal')}, "
            f"{_count(len(network.inputs), 'input')}, {_count(len(network.outputs), 'output')} "
            f"({_count(warnings, 'warning')})")
