"""What an ebn tick reads that depends on its truths alone, kept per truth pattern.

A behavior's executability, the link entries' factors and expectations and their layout
for the absmax (`runtime.ebn_absmax.ActiveLinks`), and the goal entries' expectations are
functions of the sensors' truths τ: a tick that repeats a pattern (a robot's sensors do, a
benchmark's drawn patterns do) takes them from here instead of deriving them again, as
rule mkc takes a pattern's links from `PythonBackend.links`.  The cache is bounded as
that one is, in patterns and in what they hold (at most 512 patterns and 10,000,000
numbers, ~80 MB, in all; cleared when full); once most ticks bring a new pattern, a new
one's layout is the one that pays for a single tick (`active_links`' choice), replaced
by the carrying entries' own when the pattern comes again.  A hit returns the arrays a miss
computes, so traces do not depend on it (the arrays are shared: nobody writes them).
What a pattern keeps is kept small on purpose: a first pass over new patterns spends as
much on the fresh memory it touches as on the arithmetic.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bndsl.runtime.ebn_absmax import ActiveLinks, active_links, held_cells

PATTERN_ENTRIES = 512
PATTERN_CELLS = 10_000_000
"""At most this many patterns, and this many numbers in all."""
TRIAL = PATTERN_ENTRIES
"""After this many new patterns, a new one gets the one-tick layout while most ticks
bring a new pattern (a cycle of up to a full cache's patterns is laid out once)."""


@dataclass(frozen=True)
class PatternTerms:
    """One truth pattern's terms: ``executability`` e(k) and ``executable`` (e > 0) per
    behavior; ``goal_ex`` per goal entry its expectation; ``factor`` and ``ex`` per link
    entry (`EbnLinks.link_factors`), kept only for the sequential spread, which reads
    them entry by entry; ``active`` the entries' layout, ``tailored`` when it holds the
    carrying entries only (else the one that paid for a single tick)."""

    executability: np.ndarray
    executable: np.ndarray
    goal_ex: np.ndarray
    factor: np.ndarray | None
    ex: np.ndarray | None
    active: ActiveLinks
    tailored: bool


class PatternCache:
    """`PatternTerms` by truth pattern, for one network's `EbnLinks`."""

    def __init__(self, links, entry_terms: bool = False):
        """``entry_terms``: keep each pattern's per-entry factors and expectations."""
        self.links = links
        self.entry_terms = entry_terms
        self._kept: dict[bytes, PatternTerms] = {}
        self._cells = 0
        self.lookups = 0
        self.misses = 0

    def terms(self, truths: np.ndarray, key: bytes | None = None) -> PatternTerms:
        """The terms of ``truths`` (float64[S]); ``key`` identifies them when the caller
        has a shorter exact key (distinct truths, distinct keys), else their bytes."""
        key = truths.tobytes() if key is None else key
        self.lookups += 1
        found = self._kept.get(key)
        if found is not None and found.tailored:
            return found
        if found is None:
            self.misses += 1
            found = self._derive(truths, self.misses <= TRIAL or 2 * self.misses < self.lookups)
        else:                  # seen before with a one-tick layout: it repeats after all
            self._cells -= self._held(found)
            found = self._derive(truths, True)
            del self._kept[key]
        cells = self._held(found)
        if len(self._kept) >= PATTERN_ENTRIES or self._cells + cells > PATTERN_CELLS:
            self._kept.clear()
            self._cells = 0
        self._kept[key] = found
        self._cells += cells
        return found

    @staticmethod
    def _held(terms: PatternTerms) -> int:
        return (held_cells(terms.active) + 2 * len(terms.executability)
                + (2 * len(terms.factor) if terms.factor is not None else 0))

    def _derive(self, truths: np.ndarray, repeating: bool) -> PatternTerms:
        """``repeating``: lay the carrying entries out (paid once, read every round of
        every tick with this pattern); otherwise as `active_links` chooses for one tick."""
        links = self.links
        executability = links.executability(truths)
        factor, ex = links.link_factors(truths)
        goal_ex = links.goal_expectations(truths)
        active = active_links(links, factor, ex, keep_idle=False if repeating else None)
        if not self.entry_terms:
            factor = ex = None
        return PatternTerms(executability, executability > 0.0, goal_ex, factor, ex, active, repeating)
