"""`bnc graph FILE --format dot|json|svg|png [-o FILE]`: the link graph (Figure 5)."""

from __future__ import annotations

import argparse
import json

from bndsl.cli.errors import InputError, UsageError
from bndsl.cli.commands._load import load_or_report
from bndsl.exporters import render_dot, to_dot
from bndsl.linkgraph import graph_json


def register(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser("graph", help="export the link graph as DOT or JSON, or render it with Graphviz")
    parser.add_argument("file", help="the .bn program")
    parser.add_argument("--format", choices=("dot", "json", "svg", "png"), default="dot")
    parser.add_argument("-o", "--output", help="write to this file (required for svg and png)")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    network = load_or_report(args.file)
    if args.format in ("svg", "png"):
        if not args.output:
            raise UsageError(f"--format {args.format} needs -o FILE")
        try:
            render_dot(to_dot(network), args.format, args.output)
        except RuntimeError as exc:
            raise InputError(str(exc)) from None
        return 0
    text = to_dot(network) if args.format == "dot" else json.dumps(graph_json(network), indent=2) + "\n"
    if args.output:
        try:
            with open(args.output, "w", encoding="utf-8") as handle:
                handle.write(text)
        except OSError as exc:
            raise InputError(f"cannot write `{args.output}`: {exc.strerror}") from None
    else:
        print(text, end="")
    return 0
