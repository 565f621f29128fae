"""The synchronous per-goal absmax of rule `ebn`, vectorized (spec/semantics.md section 14).

Each behavior keeps, per goal, the value of largest magnitude among its goal link and the
link entries into it, the first of equal magnitudes winning and only a nonzero value
replacing 0.0.  `runtime.ebn._row` states that rule behaviour by behaviour; this module
computes the same bits for all behaviors and goals at once: per receiver the largest and
the smallest entry value (exact, whatever order they are compared in), the one of larger
magnitude of the two, and a scalar walk in tie order for the rare cells where they are
exact opposites.  The entries are laid out slot by slot (`ActiveLinks`) so that each
comparison is one contiguous block; a layout is made once per truth pattern
(`runtime.ebn_patterns`) or per tick.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

IDLE_CELLS = 20_000
"""How many idle cells (link entries that carry nothing this tick, times goals) the
absmax may pass over rather than lay the carrying entries out anew: a new layout costs
about a hundred microseconds, some tens of thousands of cells of arithmetic."""

BLOCK_CELLS = 100_000
"""Up to this many entry cells (entries × goals, 800 kB) the entry values are computed in
one pass before the slot comparisons (fewer numpy calls); above it slot by slot, so that
each block stays in cache."""

EXPAND_CELLS = 16_000
"""Up to this many entry cells the factors are repeated per goal (`ActiveLinks`): a
product with a column broadcast over 2-5 goals runs several times slower than a plain
one (+5-7 % ticks/s at 3 goals on the bench network); above it the repeated arrays of
the patterns a tick cycles through cost more in memory traffic than they save (measured
at 10 goals)."""


@dataclass(frozen=True)
class ActiveLinks:
    """The link entries of one tick that can carry anything (factor and expectation both
    nonzero: a zero product never beats the initial 0.0), laid out slot by slot.

    ``receivers`` are the behaviors receiving at least one entry, by descending number of
    entries (ties by index); slot j, ``slots[j] = (begin, end)``, holds the j-th entry in
    tie order of each of the first ``end − begin`` receivers.  So one pass per slot
    compares a contiguous block of entries with the best so far of a prefix of the
    receivers, in the order the plain spread (`_row`) compares them.  ``certain``: every
    expectation is 1.0, so multiplying by it is left out (x · 1.0 is x) and ``ex`` is
    empty.  ``row_of`` gives each behavior's position among the receivers, or their
    number when it receives none (a row of zeros there): the per-goal activations are then
    one gather of rows, where a scatter of rows into zeros costs several times more.
    ``factor_rows`` repeats each factor per goal (float64[entries, G]) for a few goals, up
    to `EXPAND_CELLS`."""

    source: np.ndarray
    factor: np.ndarray
    ex: np.ndarray
    receivers: np.ndarray
    slots: tuple[tuple[int, int], ...]
    certain: bool
    row_of: np.ndarray
    factor_rows: np.ndarray | None


def active_links(links, factor: np.ndarray, ex: np.ndarray, keep_idle: bool | None = None) -> ActiveLinks:
    """The tick's `ActiveLinks` over ``links`` (`runtime.ebn.EbnLinks`): every entry in the
    network's own layout (``keep_idle``; an idle entry's 0.0 changes no largest or smallest
    value that decides), or only the carrying ones laid out anew; None chooses by
    `IDLE_CELLS`."""
    carrying = (factor != 0.0) & (ex != 0.0)
    if keep_idle is None:
        keep_idle = (links.n_links - int(np.count_nonzero(carrying))) * links.n_goals <= IDLE_CELLS
    if keep_idle:
        entries, receivers, slots = links.layout
    else:
        order = links.by_target[carrying[links.by_target]]
        entries, receivers, slots = slot_layout(links, order)
    entry_ex = ex[entries]
    certain = bool((entry_ex == 1.0).all())
    row_of = np.full(links.plan.n_behaviors, len(receivers), dtype=np.intp)
    row_of[receivers] = np.arange(len(receivers))
    entry_factor, G = factor[entries], links.n_goals
    factor_rows = np.repeat(entry_factor, G).reshape(-1, G) if 1 < G and len(entries) * G <= EXPAND_CELLS else None
    return ActiveLinks(links.link_source[entries], entry_factor, entry_ex[:0] if certain else entry_ex,
                       receivers, slots, certain, row_of, factor_rows)


def held_cells(active: ActiveLinks) -> int:
    """How many numbers ``active`` holds (what a cache of them bounds)."""
    rows = () if active.factor_rows is None else (active.factor_rows,)
    return sum(array.size for array in (active.source, active.factor, active.ex, active.row_of) + rows)


def slot_layout(links, order: np.ndarray) -> tuple[np.ndarray, np.ndarray, tuple[tuple[int, int], ...]]:
    """The entries ``order`` (by receiver, in tie order) slot by slot (`ActiveLinks`): the
    entries' positions, the receivers and the slots."""
    if not len(order):
        return order, order, ()
    receiving = links.link_target[order]
    first = np.flatnonzero(np.concatenate(([True], receiving[1:] != receiving[:-1])))
    counts = np.diff(np.append(first, len(order)))
    by_count = np.argsort(-counts, kind="stable")
    first, counts = first[by_count], counts[by_count]
    sizes = np.searchsorted(-counts, -np.arange(int(counts[0])), side="left")   # receivers with > j entries
    ends = np.cumsum(sizes).tolist()
    return order[_slot_entries(first, sizes)], receiving[first], tuple(zip([0] + ends[:-1], ends))


def _slot_entries(first: np.ndarray, sizes: np.ndarray) -> np.ndarray:
    """Positions of the entries slot by slot: for slot j, ``first[:sizes[j]] + j``."""
    return np.concatenate([first[:n] + j for j, n in enumerate(sizes.tolist())])


def goal_activations(links, terms: np.ndarray, spread_from: np.ndarray, factor: np.ndarray,
                     ex: np.ndarray, active: ActiveLinks | None = None) -> np.ndarray:
    """The synchronous per-goal activations from dense goal-link ``terms`` (as
    `EbnLinks.goal_terms` gives them: 0.0 but where a behavior has a goal link); ``active``
    (`active_links`) may be passed once per tick."""
    active = active if active is not None else active_links(links, factor, ex)
    return absmax(links, terms.ravel()[links.goal_cell], spread_from, active)


def absmax(links, own: np.ndarray, spread_from: np.ndarray, active: ActiveLinks) -> np.ndarray:
    """float64[B, G]: the synchronous per-goal activations, vectorized over the entries
    and goals.  ``own`` is each goal entry's goal-link value (`EbnLinks.goal_cell` says
    its cell); ``spread_from`` σ(a) per behavior and goal.

    Per receiver the largest and the smallest entry value; of the two the one of larger
    magnitude, max(high, −low), with the sign of high + low (the rounded sum has the sign
    of the exact one), and where they are exact opposites the first of them in tie order.
    The goal link comes before every entry, so it stays on a tie.  −0.0 never beats 0.0:
    results are normalized by + 0.0."""
    B, G = links.plan.n_behaviors, links.n_goals
    if active.slots and G:
        high, low = _entry_extremes(active, spread_from)
        total = high + low
        even = np.flatnonzero((total == 0.0) & (high != 0.0))    # +x and −x: the first wins
        rows = np.empty((len(high) + 1,) + high.shape[1:])  # the receivers', then zeros
        chosen = rows[:-1]
        np.negative(low, out=chosen)
        np.maximum(high, chosen, out=chosen)
        np.copysign(chosen, total, out=chosen)
        for cell in even.tolist():
            r, g = divmod(cell, G)
            chosen.ravel()[cell] = _first_of_magnitude(active, spread_from, r, g, float(-low.ravel()[cell]))
        chosen += 0.0
        rows[-1] = 0.0
        result = np.take(rows, active.row_of, axis=0).reshape(B, G)
    else:
        result = np.zeros((B, G))
    cells = links.goal_cell
    if len(cells):
        flat = result.ravel()
        entry = flat[cells]
        merged = np.where(np.abs(own) >= np.abs(entry), own, entry)
        merged += 0.0
        flat[cells] = merged
    return result


def _entry_extremes(active: ActiveLinks, spread_from: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per receiver (in ``active.receivers`` order) and goal, the largest and the smallest
    entry value (factor · σ(a)) · ex; one goal as flat arrays."""
    G = spread_from.shape[1]
    source, certain = active.source, active.certain
    if G == 1:
        spread_from = spread_from.ravel()
        factor, ex = active.factor, active.ex
    else:
        factor = active.factor[:, None] if active.factor_rows is None else active.factor_rows
        ex = active.ex[:, None]
    first = active.slots[0][1]
    if len(source) * G <= BLOCK_CELLS:
        values = np.take(spread_from, source, axis=0)
        np.multiply(factor, values, out=values)
        if not certain:
            np.multiply(values, ex, out=values)
        high, low = values[:first].copy(), values[:first]
        for begin, end in active.slots[1:]:
            n = end - begin
            block = values[begin:end]
            np.maximum(high[:n], block, out=high[:n])
            np.minimum(low[:n], block, out=low[:n])
        return high, low
    high = low = spread_from[:0]
    for begin, end in active.slots:
        n = end - begin
        values = np.take(spread_from, source[begin:end], axis=0)
        np.multiply(factor[begin:end], values, out=values)
        if not certain:
            np.multiply(values, ex[begin:end], out=values)
        if begin == 0:
            high, low = values, values.copy()
        else:
            np.maximum(high[:n], values, out=high[:n])
            np.minimum(low[:n], values, out=low[:n])
    return high, low


def _first_of_magnitude(active: ActiveLinks, spread_from: np.ndarray, r: int, g: int, magnitude: float) -> float:
    """Receiver ``r``'s first entry (slot order) for goal ``g`` of the given magnitude."""
    for begin, end in active.slots:
        if r >= end - begin:
            break
        entry = begin + r
        value = float(active.factor[entry]) * float(spread_from[active.source[entry], g])
        if not active.certain:
            value = value * float(active.ex[entry])
        if abs(value) == magnitude:
            return value
    raise AssertionError("no entry of the largest magnitude")


def goal_sums(per_goal: np.ndarray) -> np.ndarray:
    """Each behavior's per-goal activations added left to right from 0.0, goal by goal
    (a column at a time: numpy's reductions may pair terms, and its accumulation along
    short rows is slower than the loop)."""
    if not per_goal.shape[1]:
        return np.zeros(per_goal.shape[0])
    total = per_goal[:, 0] + 0.0
    for g in range(1, per_goal.shape[1]):
        total += per_goal[:, g]
    return total
