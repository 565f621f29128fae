"""Argument types shared by the subcommands, so every count option reads and fails alike."""

from __future__ import annotations

import argparse


def _integer(text: str, minimum: int, wanted: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected {wanted}, got `{text}`") from None
    if value < minimum:
        raise argparse.ArgumentTypeError(f"expected {wanted}, got `{text}`")
    return value


def positive(text: str) -> int:
    """An integer >= 1 (ticks, trials, breadth, depth)."""
    return _integer(text, 1, "a positive integer")


def non_negative(text: str) -> int:
    """An integer >= 0 (seeds, worker counts where 0 means in-process)."""
    return _integer(text, 0, "0 or more")
