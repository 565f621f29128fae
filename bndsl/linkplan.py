"""The link plan: what every spreading engine needs from a network's lists, derived once.

A behavior network's links are fixed by its lists (Maes 1989; spec/semantics.md sections
4-5); only which of them carry activation changes per tick.  This module derives them
from the IR once, for every consumer: the link-graph export (`bndsl.linkgraph`), the
numpy engine and the generated Python kernels (`bndsl.runtime.spreading`), and the C
tables (`bndsl.codegen.tables`).  So a pair, a list size or a divisor has one definition.

- A list as the semantics count it: each entry once, ascending.
- *Enabling* pairs ``(holder, other)``: some sensor is a precondition of ``holder`` and
  in ``other``'s add list (P(holder, other) and U(other, holder) when active).
- *Conflicting* pairs ``(holder, other)``: some sensor is a precondition of ``holder``
  and in ``other``'s delete list (C(holder, other)).
- A negated precondition ``not p`` (rule ebn; ``pre_negated``) turns both around: the
  behaviors that delete p enable it, those that add p conflict with it.
- Pairs are ordered by (holder, other), each with its shared sensors ascending: the
  order of every sum over pairs (section 3).
- Maes's divisors (section 5): #M, #A, #U per sensor, #A, #U per goal, and the list
  sizes #c, #a, #d per behavior, where a goal naming a sensor in the same list is one
  proposition.

Built with per-sensor indexes, so the cost is linear in the number of links.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass
from typing import Sequence

from bndsl import ir


@dataclass(frozen=True)
class Pair:
    """Two distinct behaviors linked through ``shared`` sensors (ascending, at least one)."""

    holder: int
    other: int
    shared: tuple[int, ...]


@dataclass(frozen=True)
class LinkPlan:
    n_behaviors: int
    n_sensors: int
    n_goals: int
    pre: tuple[tuple[int, ...], ...]
    add_sensors: tuple[tuple[int, ...], ...]
    del_sensors: tuple[tuple[int, ...], ...]
    add_goals: tuple[tuple[int, ...], ...]
    del_goals: tuple[tuple[int, ...], ...]
    enabling: tuple[Pair, ...]
    conflicting: tuple[Pair, ...]
    conflict_reverse: tuple[int, ...]
    """Per conflicting pair, the index of the reverse pair (other, holder), -1 for none."""
    needers: tuple[int, ...]
    """#M(s): behaviors with s in their preconditions, per sensor."""
    adders: tuple[int, ...]
    """#A(s), per sensor."""
    deleters: tuple[int, ...]
    """#U(s), per sensor."""
    goal_adders: tuple[int, ...]
    """#A(g): behaviors with goal g in their add list, per goal."""
    goal_deleters: tuple[int, ...]
    """#U(g), per goal."""
    pre_size: tuple[float, ...]
    """#c(b), per behavior."""
    add_size: tuple[float, ...]
    """#a(b): sensors and goals, a goal naming a listed sensor counted once."""
    del_size: tuple[float, ...]
    """#d(b), likewise."""
    pre_negated: tuple[tuple[int, ...], ...] = ()
    """Per behavior, the sensors of ``pre`` written ``not NAME`` (rule ebn), ascending;
    such a precondition's truth is 1 − τ."""
    permanent_goals: tuple[int, ...] = ()
    """The permanent goals, ascending: the terms that spread a goal's want read 1 for
    them, achieved or not; protection (maes89) still reads 1 − G."""

    @property
    def goal_behaviors(self) -> tuple[int, ...]:
        """The behaviors that list a goal (whose Δ2 is not just 0.0), ascending."""
        return tuple(k for k in range(self.n_behaviors) if self.add_goals[k] or self.del_goals[k])


def unique(entries: Sequence[int]) -> tuple[int, ...]:
    """A list's entries as the semantics count them: each once, ascending."""
    return tuple(sorted(set(entries)))


def entries(rows: Sequence[Sequence[int]]) -> tuple[list[int], list[int]]:
    """(owner, item) of every entry of ``rows``, row by row: the flat form of a CSR table."""
    owners = [owner for owner, row in enumerate(rows) for _ in row]
    items = [item for row in rows for item in row]
    return owners, items


def csr(rows: Sequence[Sequence[int]]) -> tuple[list[int], list[int]]:
    """``(starts, values)``: row k is ``values[starts[k]:starts[k + 1]]``."""
    starts, values = [0], []
    for row in rows:
        values.extend(row)
        starts.append(len(values))
    return starts, values


def pair_entries(pairs: Sequence[Pair]) -> tuple[list[int], list[int]]:
    """(pair index, shared sensor) of every shared sensor of ``pairs``, in pair order."""
    return entries([p.shared for p in pairs])


def first_entries(pairs: Sequence[Pair]) -> list[int]:
    """Per pair, the position of its first shared sensor in `pair_entries`."""
    positions, at = [], 0
    for p in pairs:
        positions.append(at)
        at += len(p.shared)
    return positions


def _pairs(*matches: tuple[Sequence[tuple[int, ...]], Sequence[tuple[int, ...]]]) -> tuple[Pair, ...]:
    """Ordered pairs (holder, other), holder != other, where for one of the ``(pre,
    given)`` matches a sensor of holder's ``pre`` row is in other's ``given`` row, sorted
    by (holder, other), each pair's shared sensors ascending."""
    shared: dict[tuple[int, int], set[int]] = {}
    for pre, given in matches:
        givers: dict[int, list[int]] = {}
        for other, row in enumerate(given):
            for s in row:
                givers.setdefault(s, []).append(other)
        for holder, row in enumerate(pre):
            for s in row:
                for other in givers.get(s, ()):
                    if other != holder:
                        shared.setdefault((holder, other), set()).add(s)
    return tuple(Pair(h, o, tuple(sorted(props))) for (h, o), props in sorted(shared.items()))


def derive(network: ir.Network) -> LinkPlan:
    """The link plan of ``network``."""
    behaviors = network.behaviors
    pre = tuple(unique(b.pre) for b in behaviors)
    add_sensors = tuple(unique(b.add_sensors) for b in behaviors)
    del_sensors = tuple(unique(b.del_sensors) for b in behaviors)
    add_goals = tuple(unique(b.add_goals) for b in behaviors)
    del_goals = tuple(unique(b.del_goals) for b in behaviors)
    negated = tuple(unique(b.pre_negated) for b in behaviors)
    positive = tuple(tuple(s for s in row if s not in held) for row, held in zip(pre, negated))
    enabling = _pairs((positive, add_sensors), (negated, del_sensors))
    conflicting = _pairs((positive, del_sensors), (negated, add_sensors))
    index = {(p.holder, p.other): k for k, p in enumerate(conflicting)}
    reverse = tuple(index.get((p.other, p.holder), -1) for p in conflicting)

    def per(count: Counter, n: int) -> tuple[int, ...]:
        return tuple(count[i] for i in range(n))

    def counted(rows) -> Counter:
        return Counter(item for row in rows for item in row)

    def list_size(sensors: tuple[int, ...], goals: tuple[int, ...]) -> float:
        extra = sum(0.0 if network.goals[g].sensor is not None and network.goals[g].sensor in sensors else 1.0
                    for g in goals)
        return float(len(sensors)) + extra

    S, G = len(network.sensors), len(network.goals)
    return LinkPlan(
        n_behaviors=len(behaviors), n_sensors=S, n_goals=G,
        pre=pre, add_sensors=add_sensors, del_sensors=del_sensors, add_goals=add_goals, del_goals=del_goals,
        enabling=enabling, conflicting=conflicting, conflict_reverse=reverse,
        needers=per(counted(pre), S), adders=per(counted(add_sensors), S), deleters=per(counted(del_sensors), S),
        goal_adders=per(counted(add_goals), G), goal_deleters=per(counted(del_goals), G),
        pre_size=tuple(float(len(row)) for row in pre),
        add_size=tuple(list_size(s, g) for s, g in zip(add_sensors, add_goals)),
        del_size=tuple(list_size(s, g) for s, g in zip(del_sensors, del_goals)),
        pre_negated=negated,
        permanent_goals=tuple(j for j, g in enumerate(network.goals) if g.permanent),
    )
