"""`bnc graph FILE --format dot|json|svg|png [-o FILE] [--renderer auto|graphviz|matplotlib]`:
the link graph (Figure 5).  Pictures come from Graphviz when its `dot` is installed and
from matplotlib (always installed) otherwise, both with a legend of the edge styles."""

from __future__ import annotations

import argparse

from bndsl.cli.errors import InputError, UsageError
from bndsl.cli.commands._load import load_or_report
from bndsl.exporters import graph_json_text, graphviz_available, render_dot, to_dot
from bndsl.linkgraph import graph_json


def register(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser("graph", help="export the link graph as DOT or JSON, or draw it as SVG or PNG")
    parser.add_argument("file", help="the .bn program")
    parser.add_argument("--format", choices=("dot", "json", "svg", "png"), default="dot")
    parser.add_argument("-o", "--output", help="write to this file (required for svg and png)")
    parser.add_argument("--renderer", choices=("auto", "graphviz", "matplotlib"), default="auto",
                        help="who draws svg and png: Graphviz's dot, matplotlib, or auto (default: "
                             "dot when installed, else matplotlib)")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    network = load_or_report(args.file)
    if args.format in ("svg", "png"):
        if not args.output:
            raise UsageError(f"--format {args.format} needs -o FILE")
        use_dot = args.renderer == "graphviz" or (args.renderer == "auto" and graphviz_available())
        try:
            if use_dot:
                render_dot(to_dot(network), args.format, args.output)
            else:
                from bndsl.graph_picture import render_graph

                render_graph(graph_json(network), args.output, args.format)
        except RuntimeError as exc:
            raise InputError(str(exc)) from None
        except OSError as exc:
            raise InputError(f"cannot write `{args.output}`: {exc.strerror or exc}") from None
        return 0
    text = to_dot(network) if args.format == "dot" else graph_json_text(network)
    if args.output:
        try:
            with open(args.output, "w", encoding="utf-8") as handle:
                handle.write(text)
        except OSError as exc:
            raise InputError(f"cannot write `{args.output}`: {exc.strerror}") from None
    else:
        print(text, end="")
    return 0
