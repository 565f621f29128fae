"""Parse and check in one call: source text or a file in, a checked `ir.Network` out.

The stages themselves are `parser` (lark grammar → `ast`) and `checker` (AST → `ir.Network`,
collecting `diagnostics`); these helpers run them together and never raise on bad input
(except `load`/`loads`, which raise `CheckFailed` listing every error).
"""

from __future__ import annotations

from pathlib import Path

from bndsl.diagnostics import CheckFailed, Diagnostic

__all__ = ["check_source", "check_file", "read_source", "load", "loads"]


def check_source(source: str, filename: str = "<input>"):
    """Parse and check ``source``: ``(network or None, diagnostics)``; never raises on bad input."""
    import gc

    from bndsl.checker import check_program
    from bndsl.parser import parse

    # Parsing allocates millions of small objects that all stay alive; the cyclic garbage
    # collector would rescan them again and again (a third of the time on 10k behaviors).
    enabled = gc.isenabled()
    gc.disable()
    try:
        program, diagnostics = parse(source, filename)
        network, more = check_program(program, filename) if program is not None else (None, [])
    finally:
        # Everything allocated meanwhile still counts as young: the next collections would
        # walk it all twice to age it.  A freeze and unfreeze moves it to the oldest
        # generation in one step, where full collections still find any cycle.
        gc.freeze()
        gc.unfreeze()
        if enabled:
            gc.enable()
    diagnostics = diagnostics + more
    if any(d.is_error for d in diagnostics):
        network = None
    return network, sorted(diagnostics, key=lambda d: (d.span.line, d.span.col))


MAX_SOURCE_BYTES = 64 * 1024 * 1024
"""The largest program `bnc` reads (64 MiB; the shipped examples are a few KB)."""


def read_source(path: str | Path) -> tuple[str | None, list[Diagnostic]]:
    """The text of ``path``, or a BN0004/BN0005 diagnostic when it cannot be read as UTF-8."""
    from bndsl.diagnostics import NO_SPAN, DiagnosticSink

    sink = DiagnosticSink()
    p = Path(path)
    try:
        with p.open("rb") as handle:
            data = handle.read(MAX_SOURCE_BYTES + 1)      # bounded: /dev/zero has no end
        if len(data) > MAX_SOURCE_BYTES:
            sink.error("BN0004", NO_SPAN, f"cannot read `{path}`: it is larger than {MAX_SOURCE_BYTES} bytes "
                                          f"(the limit for a program)")
            return None, sink.items
    except IsADirectoryError:
        sink.error("BN0004", NO_SPAN, f"cannot read `{path}`: it is a directory")
        return None, sink.items
    except FileNotFoundError:
        sink.error("BN0004", NO_SPAN, f"cannot read `{path}`: no such file")
        return None, sink.items
    except OSError as exc:
        sink.error("BN0004", NO_SPAN, f"cannot read `{path}`: {exc.strerror or exc}")
        return None, sink.items
    try:
        return data.decode("utf-8"), []
    except UnicodeDecodeError as exc:
        before = data[: exc.start]
        line = before.count(b"\n") + 1
        line_start = before.rfind(b"\n") + 1
        col = len(data[line_start: exc.start].decode("utf-8")) + 1   # characters, as elsewhere
        from bndsl.diagnostics import Span

        sink.error("BN0005", Span.point(line, col), f"`{path}` is not valid UTF-8 (byte 0x{data[exc.start]:02x})")
        return None, sink.items


def check_file(path: str | Path):
    """``(network or None, diagnostics, source or None)`` for a file on disk."""
    source, diagnostics = read_source(path)
    if source is None:
        return None, diagnostics, None
    network, diagnostics = check_source(source, str(path))
    return network, diagnostics, source


def loads(source: str, filename: str = "<input>"):
    """The checked `ir.Network` of ``source``; raises `CheckFailed` listing every error."""
    network, diagnostics = check_source(source, filename)
    if network is None:
        raise CheckFailed(filename, source, [d for d in diagnostics if d.is_error])
    return network


def load(path: str | Path):
    """The checked `ir.Network` of a `.bn` file; raises `CheckFailed` listing every error."""
    network, diagnostics, source = check_file(path)
    if network is None:
        raise CheckFailed(str(path), source or "", [d for d in diagnostics if d.is_error])
    return network
