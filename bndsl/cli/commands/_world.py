"""The world options every command that runs a network shares: naming a world, its ``-W``
options, and turning the world's failures into one-line errors (a traceback with --debug)."""

from __future__ import annotations

import argparse
import sys
import traceback

from bndsl.cli.errors import InputError, UsageError
from bndsl.runtime.worlds import WORLD_HELP, WorldError, create_world


def add_world_arguments(parser: argparse.ArgumentParser, *, required: bool = True, group=None) -> None:
    """``--world`` (any world name), ``-W KEY=VALUE`` and ``--debug``."""
    target = group if group is not None else parser
    target.add_argument("--world", required=required, metavar="WORLD", help=f"the world to run in: {WORLD_HELP}")
    parser.add_argument("--world-option", "-W", action="append", default=[], metavar="KEY=VALUE",
                        help="an option for the world's constructor (repeatable), e.g. -W noise=off")
    parser.add_argument("--debug", action="store_true", help="show the traceback when the world raises")


def parse_world_options(pairs: list[str]) -> dict[str, str]:
    options: dict[str, str] = {}
    for pair in pairs:
        key, sep, value = pair.partition("=")
        if not sep or not key:
            raise UsageError(f"--world-option expects KEY=VALUE, got `{pair}`")
        options[key] = value
    return options


def open_world(path: str, name: str, network, options: dict[str, str]):
    """The `BoundWorld` ``name`` for ``network``; `InputError` naming ``path`` if it cannot be."""
    try:
        return create_world(name, network, options)
    except WorldError as exc:
        message = str(exc)
        raise InputError(message if message.startswith(path) else f"{path}: {message}") from None


def world_failed(exc: BaseException, debug: bool) -> InputError:
    """The one-line error for a world that raised; with ``debug`` its traceback goes first."""
    if debug and not isinstance(exc, WorldError):
        cause = exc.__cause__ or exc
        traceback.print_exception(type(cause), cause, cause.__traceback__, file=sys.stderr)
    return InputError(str(exc))
