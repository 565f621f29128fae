"""The link entries of rule `ebn` (spec/semantics.md section 14), derived once from the link plan.

Every ebn engine spreads over the same entries in the same order: the Python engines
(`bndsl.runtime.ebn.EbnLinks`) and the generated C (`bndsl.codegen.ebn`), so a link's
gain, expectation and place in the absmax's tie order have one definition.

- A *goal entry* per added goal (gain +γ) then per deleted goal (gain −δ) of each
  behavior, behaviors in declaration order; where a behavior lists a goal twice the
  later entry is the one that counts (the deleted one).
- A *link entry* per shared sensor of each enabling pair (successor, gain +γ, into the
  adder), then of each conflicting pair (conflictor, gain −δ, into the deleter), pairs in
  the link plan's order: that order, made stable by receiving behavior, is the order of
  the absmax's ties.
- An entry's expectation is ``prob`` times the truth of sensor ``degree`` (-1: none),
  from the effect entry that makes the link: for a goal entry of ``goal not p`` the
  ``del p`` (added goal) or ``add p`` (deleted goal) entry; for a link entry whose holder
  needs ``not p`` (``negated``) the other's ``del p`` (successor) or ``add p`` (conflictor).
"""

from __future__ import annotations

from dataclasses import dataclass

from bndsl import ir
from bndsl.linkplan import LinkPlan

NO_DEGREE = -1


@dataclass(frozen=True)
class GoalEntry:
    """Behavior ``behavior``'s goal or protected-goal link for ``goal``."""

    behavior: int
    goal: int
    gain: float
    prob: float
    degree: int


@dataclass(frozen=True)
class LinkEntry:
    """A successor or conflictor link from ``source`` (the precondition holder k′) into
    ``target`` (the behavior whose effect on ``sensor`` makes it)."""

    source: int
    target: int
    sensor: int
    gain: float
    successor: bool
    prob: float
    degree: int
    negated: bool = False
    """The holder's precondition is ``not sensor``: its truth is 1 − τ."""


@dataclass(frozen=True)
class EbnEntries:
    goals: tuple[GoalEntry, ...]
    links: tuple[LinkEntry, ...]

    def by_target(self) -> list[int]:
        """The link entries' indices ordered by receiving behavior, stable: tie order."""
        return sorted(range(len(self.links)), key=lambda i: self.links[i].target)

    def goal_cells(self) -> dict[tuple[int, int], GoalEntry]:
        """(behavior, goal) -> the goal entry that counts there (the later one of two)."""
        return {(e.behavior, e.goal): e for e in self.goals}


def derive(network: ir.Network, plan: LinkPlan) -> EbnEntries:
    """The goal and link entries of ``network`` under its parameters γ and δ."""
    gamma, delta = float(network.params.gamma), float(network.params.delta)
    effect: dict[tuple[int, str, int, bool], tuple[float, int]] = {}
    for k, behavior in enumerate(network.behaviors):
        for e in behavior.effects:
            degree = NO_DEGREE if e.degree is None else e.degree
            if e.sensor is not None:
                effect[(k, "sensor", e.sensor, e.adds)] = (e.prob, degree)
            if e.goal is not None:
                effect[(k, "goal", e.goal, e.adds)] = (e.prob, degree)

    def expectation(k: int, kind: str, index: int, adds: bool) -> tuple[float, int]:
        if kind == "goal" and network.goals[index].negated:     # reached by the opposite sensor entry
            kind, index, adds = "sensor", network.goals[index].sensor, not adds
        return effect.get((k, kind, index, adds), (1.0, NO_DEGREE))

    goals = []
    for k in range(plan.n_behaviors):
        goals += [GoalEntry(k, g, gamma, *expectation(k, "goal", g, True)) for g in plan.add_goals[k]]
        goals += [GoalEntry(k, g, -delta, *expectation(k, "goal", g, False)) for g in plan.del_goals[k]]
    negated = [set(row) for row in plan.pre_negated] if plan.pre_negated else [set()] * plan.n_behaviors
    links = []
    for successor, pairs, gain in ((True, plan.enabling, gamma), (False, plan.conflicting, -delta)):
        for pair in pairs:
            for p in pair.shared:
                inverted = p in negated[pair.holder]
                links.append(LinkEntry(pair.holder, pair.other, p, gain, successor,
                                       *expectation(pair.other, "sensor", p, successor != inverted), inverted))
    return EbnEntries(tuple(goals), tuple(links))
