"""`bnc view TRACE.jsonl | RUN_DIR [-o page.html] [--frame N -o frame.png|svg] [--port P]`.

With ``-o FILE.html`` writes the viewer as one self-contained page (open it from disk,
no network needed); without ``-o`` serves it on 127.0.0.1 and prints the address until
Ctrl-C.  With ``--frame N`` draws the link graph and the world at tick N to a PNG or SVG
with matplotlib (no browser): a picture for a report or a pull request.
"""

from __future__ import annotations

import argparse
import contextlib
import sys
from pathlib import Path

from bndsl.cli.commands._arguments import port
from bndsl.cli.errors import InputError, UsageError


def register(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser("view", help="the trace viewer: an offline HTML page, served locally, or one frame as a picture")
    parser.add_argument("trace", metavar="TRACE", help="a trace (.jsonl, from bnc run --trace, step, experiment) or a run directory")
    parser.add_argument("-o", "--output", metavar="FILE",
                        help="write the page to FILE (.html), or with --frame the picture (.png or .svg)")
    parser.add_argument("--frame", type=int, metavar="N", help="draw tick N's graph and world panels to -o FILE")
    parser.add_argument("--port", type=port, default=0, help="without -o: the port to serve on (default: a free one)")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from bndsl.runtime.trace_read import TraceError, load

    try:
        traces = load(args.trace)
    except TraceError as exc:
        raise InputError(str(exc)) from None
    if args.frame is not None:
        return _frame(args, traces)
    from bndsl.runtime.viewer.page import trace_page

    with _drawable(traces):
        page = trace_page(traces)
    if args.output:
        try:
            Path(args.output).write_text(page, encoding="utf-8")
        except OSError as exc:
            raise InputError(f"cannot write `{args.output}`: {exc.strerror or exc}") from None
        print(f"wrote {args.output} ({len(traces)} trace{'s' if len(traces) != 1 else ''}, "
              f"{sum(len(t.ticks()) for t in traces)} ticks)")
        return 0
    from bndsl.runtime.viewer.live import PageServer

    try:
        server = PageServer(lambda: page, args.port)
    except OSError as exc:
        raise InputError(f"cannot serve on 127.0.0.1:{args.port}: {exc.strerror or exc}") from None
    print(f"viewer: {server.url} (Ctrl-C stops)", flush=True)
    server.wait()
    return 0


@contextlib.contextmanager
def _drawable(traces):
    """A trace whose records have the fields `check_record` asks for can still name
    things that are not there (a link to an unknown behavior, a scene without its
    arena): one line naming the trace, not a traceback."""
    try:
        yield
    except (KeyError, IndexError, TypeError, ValueError, AttributeError) as exc:
        detail = f"no `{exc.args[0]}`" if isinstance(exc, KeyError) and exc.args else str(exc)
        names = ", ".join(t.name for t in traces)
        raise InputError(f"{names}: the trace's records do not fit together as bndsl writes them ({detail})") from None


def _frame(args: argparse.Namespace, traces) -> int:
    if not args.output:
        raise UsageError("--frame N needs -o FILE.png or FILE.svg")
    fmt = Path(args.output).suffix.lower().lstrip(".")
    if fmt not in ("png", "svg"):
        raise UsageError(f"--frame writes .png or .svg, not `{args.output}`")
    trace = traces[0]
    ticks = trace.ticks()
    numbers = [t["tick"] for t in ticks]
    if args.frame not in numbers:
        span = f"{numbers[0]}..{numbers[-1]}" if numbers else "none"
        raise UsageError(f"--frame {args.frame}: the trace has no such tick (ticks: {span})")
    from bndsl.runtime.viewer.frame import render_frame

    try:
        with _drawable([trace]):
            render_frame(trace, numbers.index(args.frame), args.output, fmt)
    except OSError as exc:
        raise InputError(f"cannot write `{args.output}`: {exc.strerror or exc}") from None
    if len(traces) > 1:
        print(f"drew {trace.name} (the first of {len(traces)} traces)", file=sys.stderr)
    print(f"wrote {args.output}")
    return 0
