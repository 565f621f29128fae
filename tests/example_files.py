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


def has_c_engine(path: Path) -> bool:
    """Whether the C backend has an engine for the rule of the program at ``path``
    (`runtime.backends.check_engine` decides)."""
    import bndsl
    from bndsl.runtime.backends import check_engine

    try:
        check_engine("c", None, bndsl.load(path).params.rule)
    except ValueError:
        return False
    return True


C_EXAMPLES = [path for path in VALID_EXAMPLES if has_c_engine(path)]
"""The valid examples the C backend compiles."""
