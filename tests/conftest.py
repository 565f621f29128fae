"""Session-wide test hooks: the one-line account of the cross-compiled targets."""

from __future__ import annotations

import pytest

import cross_targets

CROSS_MODULES = {"test_cross_targets.py", "test_examples_c.py"}
_collected = pytest.StashKey[bool]()


def pytest_collection_modifyitems(session, config, items) -> None:
    config.stash[_collected] = any(item.path.name in CROSS_MODULES for item in items)


def pytest_terminal_summary(terminalreporter, exitstatus, config) -> None:
    """After a run that collected the cross tests, say which targets ran and which were
    skipped for want of a compiler or emulator (one line, whatever is missing)."""
    if config.stash.get(_collected, False):
        terminalreporter.write_line(cross_targets.summary())
