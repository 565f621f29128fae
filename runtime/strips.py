"""A STRIPS network as bitsets: the states, effects and lower bound the best-first search reads.

A network whose every sensor is a state proposition, whose goals are bare ``goal NAME``
on them, which reads no inputs and runs under ``params { state = strips }`` (what
`bnc import` writes) is a classical STRIPS problem: a state is the set of true
propositions, bit i standing for sensor i.  Then executability, the successor of a
behavior, the goals achieved and an admissible bound on the behaviors still needed are
a few integer operations, with no observation, no numpy and no tick.  The interpreter
stays the one semantics: `StripsProblem.successor` is `Interpreter.apply_effects` under
``state = strips`` (delete, then add: a proposition in both lists ends true), and
`tests/test_strips.py` checks that they agree on every behavior of generated networks.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from bndsl import ir


def _mask(indices) -> int:
    bits = 0
    for i in indices:
        bits |= 1 << i
    return bits


@dataclass(frozen=True)
class StripsProblem:
    """Per behavior its precondition, add and delete masks; per proposition the behaviors
    that add it (``achievers``, a mask over behaviors) and the propositions every one of
    them needs (``shared``)."""

    pre: tuple[int, ...]
    add: tuple[int, ...]
    delete: tuple[int, ...]
    goal: int
    goals: tuple[int, ...]
    sensors: int
    achievers: tuple[int, ...]
    shared: tuple[tuple[int, ...], ...]

    @classmethod
    def of(cls, network: ir.Network) -> StripsProblem | None:
        """The network's STRIPS problem, or None when it is not one (see the module)."""
        if network.params.state != "strips" or network.inputs or not network.goals:
            return None
        if not all(s.is_state for s in network.sensors):
            return None
        if any(g.sensor is None or g.expr is not None or g.negated for g in network.goals):
            return None
        if any(b.pre_negated for b in network.behaviors):      # a bitset test reads positive bits only
            return None
        behaviors = network.behaviors
        pre = tuple(_mask(b.pre) for b in behaviors)
        add = tuple(_mask(b.add_sensors) for b in behaviors)
        achievers, shared = [], []
        for sensor in range(len(network.sensors)):
            adders = [k for k, b in enumerate(behaviors) if sensor in b.add_sensors]
            common = None
            for k in adders:
                common = pre[k] if common is None else common & pre[k]
            achievers.append(_mask(adders))
            shared.append(tuple(i for i in range(len(network.sensors)) if common and common >> i & 1))
        goals = tuple(g.sensor for g in network.goals)
        return cls(pre, add, tuple(_mask(b.del_sensors) for b in behaviors), _mask(goals), goals,
                   len(network.sensors), tuple(achievers), tuple(shared))

    def bits(self, counts) -> int:
        return _mask(i for i, c in enumerate(counts) if c > 0)

    def counts(self, bits: int) -> tuple[int, ...]:
        return tuple((bits >> i) & 1 for i in range(self.sensors))

    def executable(self, bits: int) -> list[int]:
        """The behaviors whose preconditions all hold, in declaration order."""
        return [k for k, p in enumerate(self.pre) if bits & p == p]

    def successor(self, bits: int, behavior: int) -> int:
        return (bits & ~self.delete[behavior]) | self.add[behavior]

    def achieved(self, bits: int) -> int:
        return (bits & self.goal).bit_count()

    def bound(self, bits: int) -> float:
        """A lower bound on the behaviors any sequence from ``bits`` to every goal needs:
        the number of pairwise disjoint *action landmarks* found (∞ when some landmark is
        empty: the goals cannot be reached).

        A proposition that is false in ``bits`` and *required* must be added by one of its
        achievers before the goals hold: every false goal is required, and so is every
        false precondition shared by all achievers of a required proposition (the first
        achiever to run needs it, and it is false now).  Each required proposition's
        achievers are a landmark (every such sequence contains one of them); landmarks
        that share no behavior need distinct steps, so counting a greedily chosen disjoint
        family, goals first, never exceeds the true distance (Zhu and Givan's backchained
        landmarks, Karpas and Domshlak's argument for action landmarks).
        """
        seen = self.goal & ~bits
        stack = [g for g in self.goals if not bits >> g & 1]
        used = count = 0
        achievers, shared = self.achievers, self.shared
        while stack:
            fact = stack.pop()
            landmark = achievers[fact]
            if not landmark:
                return math.inf
            if not landmark & used:
                count += 1
                used |= landmark
            for p in shared[fact]:
                if not (bits | seen) >> p & 1:
                    seen |= 1 << p
                    stack.append(p)
        return count
