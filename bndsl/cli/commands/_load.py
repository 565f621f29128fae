"""Shared by commands that need a valid network: check it, or print why not (exit 1)."""

from __future__ import annotations

import sys

from bndsl.frontend import check_file
from bndsl.diagnostics import render_all


class ProgramInvalid(Exception):
    """The program has errors; they have already been printed."""


def load_or_report(path: str):
    """The checked network of ``path``; diagnostics go to stderr (warnings too)."""
    network, diagnostics, source = check_file(path)
    if diagnostics and network is None:
        print(render_all(diagnostics, path, source), file=sys.stderr)
    if network is None:
        raise ProgramInvalid(path)
    return network
