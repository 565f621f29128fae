"""`bnc check FILE [--format text|json]`: report every diagnostic; exit 1 on any error."""

from __future__ import annotations

import argparse
import json
import sys

from bndsl.frontend import check_file
from bndsl.diagnostics import render_all


def register(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser("check", help="check a .bn program and report every problem")
    parser.add_argument("file", help="the .bn program")
    parser.add_argument("--format", choices=("text", "json"), default="text",
                        help="text (gcc-style, default) or json (for editors and CI)")
    parser.add_argument("--quiet", "-q", action="store_true", help="print no summary line")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    network, diagnostics, source = check_file(args.file)
    errors = sum(d.is_error for d in diagnostics)
    warnings = len(diagnostics) - errors
    if args.format == "json":
        print(json.dumps({
            "file": args.file,
            "valid": errors == 0,
            "errors": errors,
            "warnings": warnings,
            "diagnostics": [d.to_json(args.file) for d in diagnostics],
        }, indent=2))
    else:
        if diagnostics:
            print(render_all(diagnostics, args.file, source), file=sys.stderr)
        if not args.quiet:
            print(summary(args.file, network, errors, warnings), file=sys.stderr if errors else sys.stdout)
    return 1 if errors else 0


def _count(n: int, noun: str) -> str:
    return f"{n} {noun}{'s' if n != 1 else ''}"


def summary(filename: str, network, errors: int, warnings: int) -> str:
    if network is None:
        return f"{filename}: {_count(errors, 'error')}, {_count(warnings, 'warning')}"
    return (f"{filename}: network `{network.name}` is valid: {_count(len(network.behaviors), 'behavior')}, "
            f"{_count(len(network.sensors), 'sensor')}, {_count(len(network.goals), 'goal')}, "
            f"{_count(len(network.inputs), 'input')}, {_count(len(network.outputs), 'output')} "
            f"({_count(warnings, 'warning')})")
