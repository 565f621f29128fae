"""Argument types and options shared by the subcommands, so that one setting reads, fails
and is described alike in every command (exit 2 with one line, from argparse).

A setting that a program can also state (``depth``, ``breadth``, ...) is read by the same
value grammar as ``bnc sweep --param`` (`runtime.sweep_values`), against the same
catalogue entry the checker uses: one rule wherever the value comes from.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Callable

MAX_SEED = 2**63 - 1
"""Seeds are integers 0 .. 2**63 - 1 (numpy's generators take any of them)."""

MAX_TIMEOUT = 86_400.0


def _integer(text: str, minimum: int, wanted: str, maximum: int | None = None) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected {wanted}, got `{_clip(text)}`") from None
    if value < minimum or (maximum is not None and value > maximum):
        raise argparse.ArgumentTypeError(f"expected {wanted}, got `{_clip(text)}`")
    return value


def _clip(text: str) -> str:
    return text if len(text) <= 40 else text[:37] + "..."


def bounded(text: str, low: int, high: int, wanted: str) -> int:
    """An integer from ``low`` to ``high``, or the argparse error "expected WANTED"."""
    return _integer(text, low, wanted, high)


def positive(text: str) -> int:
    """An integer >= 1 (ticks, trials)."""
    return _integer(text, 1, "a positive integer")


def non_negative(text: str) -> int:
    """An integer >= 0 (worker counts where 0 means in-process)."""
    return _integer(text, 0, "0 or more")


def port(text: str) -> int:
    """A TCP port, 0 (any free one) to 65535."""
    return _integer(text, 0, "a port from 0 (a free one) to 65535", 65535)


def seed(text: str) -> int:
    """A seed: an integer from 0 to 2**63 - 1."""
    return _integer(text, 0, f"a seed from 0 to {MAX_SEED}", MAX_SEED)


def seconds(text: str) -> float:
    """A finite time in seconds, > 0 (timeouts)."""
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and 0 < value <= MAX_TIMEOUT):
        raise argparse.ArgumentTypeError(f"expected a number of seconds > 0 and <= {MAX_TIMEOUT:g}, "
                                         f"got `{_clip(text)}`")
    return value


def setting(name: str) -> Callable[[str], object]:
    """The argument type of the plan/params setting ``name``."""
    def parse(text: str):
        from bndsl.runtime.sweep_values import SweepError, parse_value, resolve_setting

        _, spec = resolve_setting(name)
        try:
            return parse_value(spec, text.strip(), swept=False)
        except SweepError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None

    parse.__name__ = name          # argparse names the type in some messages
    return parse


def output_directory(text: str) -> Path:
    """``--out DIR``: a directory that is or can become one (not empty, not a file)."""
    if not text.strip():
        raise argparse.ArgumentTypeError("expected a directory, got an empty name")
    path = Path(text)
    if path.exists() and not path.is_dir():
        raise argparse.ArgumentTypeError(f"`{text}` exists and is not a directory")
    return path


def output_file(text: str) -> str:
    """``-o FILE``: a file name (not empty, not a directory)."""
    if not text.strip():
        raise argparse.ArgumentTypeError("expected a file name, got an empty name")
    if Path(text).is_dir():
        raise argparse.ArgumentTypeError(f"`{text}` is a directory")
    return text


def add_out_option(parser: argparse.ArgumentParser, what: str) -> None:
    """``-o/--out DIR`` (required), the same in every command that writes a directory."""
    parser.add_argument("-o", "--out", required=True, type=output_directory, metavar="DIR",
                        help=f"directory for {what} (created if missing; an existing file is an error)")


def add_seed_option(parser: argparse.ArgumentParser, what: str) -> None:
    parser.add_argument("--seed", type=seed, default=0, help=f"{what} (0 to 2**63-1, default 0)")


def add_backend_option(parser: argparse.ArgumentParser) -> None:
    """``--backend``, a choice of the registered backends (`runtime.backends`)."""
    from bndsl.runtime.backends import BACKENDS

    parser.add_argument("--backend", choices=tuple(BACKENDS), default="py",
                        help="py: the Python interpreter (default); c: the network compiled to C")


def add_real_option(parser: argparse.ArgumentParser) -> None:
    """``--real``: the precision of the network's real values (`bndsl.reals`)."""
    from bndsl.reals import DOUBLE, REALS

    parser.add_argument("--real", choices=REALS, default=DOUBLE,
                        help="precision of every real value: double (default) or float, IEEE single "
                             "precision as on FPUs without double (the py backend runs it on engine numpy)")


def add_layout_option(parser: argparse.ArgumentParser) -> None:
    """``--layout``, the same in every world command (``-W`` comes with ``--world``)."""
    parser.add_argument("--layout", help="the world's layout (shorthand for -W layout=LAYOUT), e.g. khepera's "
                                         "cluttered or random:SEED (default: the world's)")
