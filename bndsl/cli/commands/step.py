"""`bnc step FILE --inputs IN.jsonl [--rule mkc|maes89] [--pretty] [--backend py|c] [--real double|float]`.

Runs a network tick by tick on recorded inputs and prints the trace
(`spec/trace.schema.json`): one JSON line per tick, or with ``--pretty`` a table for
people.  The input is streamed: each line is read, checked and run before the next is
read, so memory stays flat however long the file is.  The trace goes to a temporary file
first and is copied to stdout only once the last line has run, so a bad line gives one
``FILE:LINE: message`` error (exit 1) and no partial trace.  The checking is the Python
interpreter's, whichever backend runs the ticks.
"""

from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
from typing import Any, Iterator

from bndsl import rules
from bndsl.runtime.backends import ENGINE_NAMES
from bndsl.frontend import check_file
from bndsl.cli.commands._arguments import add_backend_option, add_real_option
from bndsl.cli.errors import InputError, UsageError
from bndsl.diagnostics import render_all


def register(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser("step", help="run a network tick by tick on recorded inputs and print the trace")
    parser.add_argument("file", help="the .bn program")
    parser.add_argument("--inputs", required=True, metavar="IN.jsonl",
                        help="one JSON object per tick mapping input names to values ('-' reads stdin)")
    parser.add_argument("--rule", choices=rules.NAMES, help="spreading dialect (default: the program's)")
    parser.add_argument("--pretty", action="store_true",
                        help="a readable per-tick table instead of JSON lines (default: JSON lines)")
    add_backend_option(parser)
    parser.add_argument("--engine", choices=ENGINE_NAMES,
                        help="force one engine variant of the backend: numpy or compiled (py), general or "
                             "unrolled (c); default: chosen by the network's size")
    add_real_option(parser)
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from bndsl.runtime.backends import BackendUnavailable, backend, check_engine, trace_lines
    from bndsl.runtime.interpreter import Interpreter
    from bndsl.runtime.trace import PrettySink, format_record, header_record

    network, diagnostics, source = check_file(args.file)
    if diagnostics:
        print(render_all(diagnostics, args.file, source), file=sys.stderr)
    if network is None:
        return 1
    try:
        runner = backend(args.backend)
        rules.check_override(network.params.rule, args.rule)
        check_engine(args.backend, args.engine, args.rule or network.params.rule, args.real)
    except (BackendUnavailable, ValueError) as exc:
        raise UsageError(str(exc)) from None
    interpreter = Interpreter(network, args.rule)
    records = read_inputs(args.inputs, interpreter)
    with tempfile.TemporaryFile("w+", encoding="utf-8") as trace:
        if args.pretty:
            sink = PrettySink(trace, interpreter)
            for record in runner(network, records, args.rule, args.engine, real=args.real):
                sink.write(record)
            sink.flush()
        else:             # the lines as the backend writes them: the C driver's are not reparsed
            # after the header, with no backend in it: every backend prints the same bytes
            header = header_record(network, "step", {"inputs": args.inputs, "rule": interpreter.rule,
                                                     **({"real": args.real} if args.real != "double" else {})})
            trace.write(format_record(header) + "\n")
            for line in trace_lines(args.backend)(network, records, args.rule, args.engine, real=args.real):
                trace.write(line + "\n")
        trace.seek(0)
        shutil.copyfileobj(trace, sys.stdout, 1 << 16)
    return 0


def read_inputs(path: str, interpreter) -> Iterator[dict[str, Any]]:
    """The input mappings of ``path``, each checked against the network's inputs, one
    line at a time (`runtime.inputs.read_lines` and `parse_line` hold the limits).

    Blank lines are skipped (they are not ticks).  Raises `InputError` naming the file
    and line for unreadable files, overlong lines, malformed JSON, non-objects and bad values.
    """
    from bndsl.runtime.inputs import InputValueError, parse_line, read_lines

    name = "<stdin>" if path == "-" else path
    try:
        stream = sys.stdin if path == "-" else open(path, encoding="utf-8")
    except OSError as exc:
        raise InputError(f"cannot read `{path}`: {exc.strerror or exc}") from None
    try:
        for number, line in read_lines(stream, name):
            try:
                record = parse_line(line.rstrip("\r\n"))
                if not isinstance(record, dict):
                    raise InputValueError("expected a JSON object mapping input names to values")
                interpreter.convert_inputs(record)
            except InputValueError as exc:
                raise InputError(f"{name}:{number}: {exc}") from None
            yield record
    except InputValueError as exc:
        raise InputError(str(exc)) from None
    except OSError as exc:
        raise InputError(f"cannot read `{path}`: {exc.strerror or exc}") from None
    finally:
        if stream is not sys.stdin:
            stream.close()
