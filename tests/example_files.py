"""The shipped example programs, split into those that check and those that must not.

`examples/broken.bn` holds a mistake on purpose (the README's first `bnc check` example), so
tests that compile or run every example take `VALID_EXAMPLES`.
"""

from __future__ import annotations

from pathlib import Path

EXAMPLES_DIR = Path(__file__).resolve().parent.parent / "examples"
INVALID_NAMES = frozenset({"broken.bn"})
ALL_EXAMPLES = sorted(EXAMPLES_DIR.glob("*.bn"))
VALID_EXAMPLES = [path for path in ALL_EXAMPLES if path.name not in INVALID_NAMES]
