"""What an ebn tick reads that depends on its truths alone, kept per truth pattern.

A behavior's executability, the link entries' factors and expectations and their layout
for the absmax (`runtime.ebn_absmax.ActiveLinks`), and the goal entries' expectations are
functions of the sensors' truths τ: a tick that repeats a pattern (a robot's sensors do, a
benchmark's drawn patterns do) takes them from here instead of deriving them again, as
rule mkc takes a pattern's links from `PythonBackend.links`.  The cache is bounded as
that one is (at most 512 patterns and about 2,000,000 link entries in all, cleared when
full); once most ticks bring a new pattern, a new one's layout is the one that pays for
a single tick (`active_links`' choice).  A hit returns the arrays a miss
computes, so traces do not depend on it (the arrays are shared: nobody writes them).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bndsl.runtime.ebn_absmax import ActiveLinks, active_links

PATTERN_ENTRIES = 512
PATTERN_LINKS = 2_000_000
"""At most this many patterns, and about this many link entries in all."""
TRIAL = 64
"""After this many patterns, stop keeping them when most ticks bring a new one."""


@dataclass(frozen=True)
class PatternTerms:
    """One truth pattern's terms: ``executability`` e(k) and ``executable`` (e > 0) per
    behavior; ``goal_ex`` per goal entry its expectation; ``factor`` and ``ex`` per link
    entry (`EbnLinks.link_factors`); ``active`` the carrying entries' layout."""

    executability: np.ndarray
    executable: np.ndarray
    goal_ex: np.ndarray
    factor: np.ndarray
    ex: np.ndarray
    active: ActiveLinks


class PatternCache:
    """`PatternTerms` by truth pattern, for one network's `EbnLinks`."""

    def __init__(self, links):
        self.links = links
        self.capacity = max(8, min(PATTERN_ENTRIES, PATTERN_LINKS // max(1, links.n_links)))
        self._kept: dict[bytes, PatternTerms] = {}
        self.lookups = 0
        self.misses = 0

    def terms(self, truths: np.ndarray, key: bytes | None = None) -> PatternTerms:
        """The terms of ``truths`` (float64[S]); ``key`` identifies them when the caller
        has a shorter exact key (distinct truths, distinct keys), else their bytes."""
        key = truths.tobytes() if key is None else key
        self.lookups += 1
        found = self._kept.get(key)
        if found is not None:
            return found
        self.misses += 1
        found = self._derive(truths, self.misses <= TRIAL or 2 * self.misses < self.lookups)
        if len(self._kept) >= self.capacity:
            self._kept.clear()
        self._kept[key] = found
        return found

    def _derive(self, truths: np.ndarray, repeating: bool) -> PatternTerms:
        """``repeating``: lay the carrying entries out (paid once, read every round of
        every tick with this pattern); otherwise as `active_links` chooses for one tick."""
        links = self.links
        executability = links.executability(truths)
        factor, ex = links.link_factors(truths)
        goal_ex = links.goal_expectations(truths)
        active = active_links(links, factor, ex, keep_idle=False if repeating else None)
        return PatternTerms(executability, executability > 0.0, goal_ex, factor, ex, active)
