"""The spreading rules' kinds of terms as array operations over link lists.

A behavior network's links are static *pairs* of behaviors that share a proposition
(precondition of one and add or delete entry of the other); whether a pair's link is
*active* depends only on the truth of its shared propositions.  So the structure is built
once (`Topology`), the links active for one sensor-truth pattern are derived once per
pattern (`TickLinks`, cached by the interpreter), and every round of spreading is a few
vectorized operations over the active edges: ``bincount(target, w * a[source])``.

Edge lists rather than dense B x B matrices because a network of 10,000 behaviors has
about 45,000 pairs but 10^8 matrix entries, and because small networks gain nothing from
a matrix product over a `bincount` of a handful of edges.

Symbols (`spec/design.md` section 3; `spec/semantics.md` is the full statement):
φ (phi) gain from a true precondition, γ (gamma) gain from a goal, δ (delta) loss from a
conflictor or a goal the behavior would undo, a the activation vector of the previous
round.  The pairs and divisors come from the link plan (`bndsl.linkplan`), the kinds of
terms and their weights from the rule (`bndsl.rules`: `mkc` the paper's, `maes89`
Maes's), so this module holds each kind of term once and no rule by name.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from bndsl import ir, linkplan, reals, rules
from bndsl.runtime.selection import TIE_TOLERANCE

RULES = rules.NAMES

_EMPTY_I = np.zeros(0, dtype=np.intp)
_EMPTY_F = np.zeros(0, dtype=np.float64)


def _sum_by(index: np.ndarray, weights: np.ndarray, length: int) -> np.ndarray:
    """float64[length]: ``weights`` summed by ``index`` (`np.bincount`, which returns
    int64 for an empty index; the spreading arithmetic needs floats throughout).
    ``bincount`` adds in float64 from 0.0 in entry order: the sums of a double network,
    and counts (exact in any precision); a float network's real sums are `_sum_by_float32`."""
    if len(index):
        return np.bincount(index, weights=weights, minlength=length)
    return np.zeros(length)


def _sum_by_float32(index: np.ndarray, weights: np.ndarray, length: int) -> np.ndarray:
    """float32[length]: ``weights`` summed by ``index`` from 0.0 in entry order, each
    addition in float32 (`np.add.at` is unbuffered: it adds one entry after the other)."""
    total = np.zeros(length, dtype=np.float32)
    np.add.at(total, index, weights)
    return total


def _array(values, dtype=np.intp) -> np.ndarray:
    return np.array(values, dtype=dtype) if len(values) else np.zeros(0, dtype=dtype)


@dataclass(frozen=True, eq=False)
class TickLinks:
    """Everything of one tick's spreading that depends only on the sensor truths.

    ``state_drive`` is Δ1 (φ per true precondition; divided by sharing in maes89).
    ``source``/``target``/``weight`` are the linear links (predecessor, successor and, in
    mkc, conflictor; weight 0 when inactive); Δ3 of the linear part is
    ``Σ weight * a[source]`` into ``target``.
    ``inhibitor``/``inhibited``/``inhibit_*`` are maes89's conflictor links, nonlinear in a
    (empty for mkc): the inhibitor takes ``min(a[inhibitor] * weight, a[inhibited])``,
    nothing when the link is mutual and the inhibitor is weaker by more than the tie
    tolerance.
    """

    executable: np.ndarray
    state_drive: np.ndarray
    source: np.ndarray
    target: np.ndarray
    weight: np.ndarray
    inhibitor: np.ndarray = field(default_factory=lambda: _EMPTY_I)
    inhibited: np.ndarray = field(default_factory=lambda: _EMPTY_I)
    inhibit_weight: np.ndarray = field(default_factory=lambda: _EMPTY_F)
    inhibit_mutual: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=bool))


class Topology:
    """The static link structure of one network under one rule, built once from the link
    plan (`bndsl.linkplan`) and the rule's weights (`bndsl.rules`).

    Entries are unique per behavior (a proposition listed twice counts once).  ``real``
    (`bndsl.reals`) is the precision of every weight and term: float64 arrays for double,
    float32 for float, with the same operations in the same order (`sum_real`).
    """

    def __init__(self, network: ir.Network, rule: str, real: str = reals.DOUBLE):
        self.spec = spec = rules.get(rule)
        self.rule = spec.name
        self.real = reals.check(real)
        self.dtype = dtype = np.float32 if real == reals.FLOAT else np.float64
        self.sum_real = _sum_by_float32 if real == reals.FLOAT else _sum_by
        """The sum by index of real terms, in the network's precision."""
        p = network.params
        rounded = reals.rounding(real)
        self.phi = dtype(rounded(p.phi))
        self.gamma, self.delta = rounded(p.gamma), rounded(p.delta)
        self.plan = plan = linkplan.derive(network)
        self.n_behaviors = B = plan.n_behaviors
        self.n_sensors = plan.n_sensors
        self.n_goals = plan.n_goals
        self.permanent_goals = plan.permanent_goals
        self.precondition_behavior, self.precondition_sensor = map(_array, linkplan.entries(plan.pre))
        self.added_goal_behavior, self.added_goal = map(_array, linkplan.entries(plan.add_goals))
        self.deleted_goal_behavior, self.deleted_goal = map(_array, linkplan.entries(plan.del_goals))
        # Enabling pairs (holder, adder): pre(holder) ∩ add(adder); the predecessor link
        # runs holder -> adder, the successor link adder -> holder.
        self.enabling_holder = _array([q.holder for q in plan.enabling])
        self.enabling_other = _array([q.other for q in plan.enabling])
        self.enabling_entry_pair, self.enabling_entry_sensor = map(_array, linkplan.pair_entries(plan.enabling))
        # Conflicting pairs (holder, deleter): pre(holder) ∩ del(deleter).
        self.conflicting_holder = _array([q.holder for q in plan.conflicting])
        self.conflicting_other = _array([q.other for q in plan.conflicting])
        self.conflicting_entry_pair, self.conflicting_entry_sensor = map(
            _array, linkplan.pair_entries(plan.conflicting))
        self.conflicting_reverse = _array(plan.conflict_reverse)
        self.enabling_first_entry = _array(linkplan.first_entries(plan.enabling))
        self.conflicting_first_entry = _array(linkplan.first_entries(plan.conflicting))
        self.n_enabling, self.n_conflicting = len(self.enabling_holder), len(self.conflicting_holder)
        self.n_preconditions = np.bincount(self.precondition_behavior, minlength=B).astype(np.float64)
        weights = spec.weights_in(plan, p, self.real)
        self.precondition_weight = _array(weights.pre, dtype)
        self.added_goal_weight = _array(weights.add_goal, dtype)
        self.deleted_goal_weight = _array(weights.del_goal, dtype)
        self.backward_entry_weight = _array(weights.backward, dtype)
        self.forward_entry_weight = _array(weights.forward, dtype)
        self.conflict_entry_weight = _array(weights.conflict, dtype)
        # a rule weighing a pair once has one weight per kind of link (`Rule.pair_weight`)
        self.backward_pair_weight = dtype(self.backward_entry_weight[0] if len(self.backward_entry_weight) else 1.0)
        self.forward_pair_weight = dtype(self.forward_entry_weight[0] if len(self.forward_entry_weight) else 0.0)
        self.conflict_pair_weight = dtype(self.conflict_entry_weight[0] if len(self.conflict_entry_weight) else 0.0)
        self.zero = dtype(0.0)
        self.linear_conflicts = spec.conflict == "linear"
        self._sensor_drive = SENSOR_DRIVES[spec.sensor_drive]
        self._pair_weights = PAIR_WEIGHTS[spec.pair_weight]
        self._conflicts = CONFLICTS[spec.conflict]
        self._goal_drive = GOAL_DRIVES[spec.goal_loss]
        # Static edges, in the order of spec/semantics.md section 3: predecessor links
        # (holder -> adder), successor links (adder -> holder), then linear conflictors.
        conflictors = self.linear_conflicts
        sources = [self.enabling_holder, self.enabling_other] + ([self.conflicting_holder] if conflictors else [])
        targets = [self.enabling_other, self.enabling_holder] + ([self.conflicting_other] if conflictors else [])
        self.link_source = np.concatenate(sources)
        self.link_target = np.concatenate(targets)
        if spec.goal_loss == "wanted":   # one sum: gains, then the losses as negative weights
            self.goal_entry_behavior = np.concatenate([self.added_goal_behavior, self.deleted_goal_behavior])
            self.goal_entry_goal = np.concatenate([self.added_goal, self.deleted_goal])
            self.goal_entry_weight = np.concatenate([self.added_goal_weight, -self.deleted_goal_weight])

    # --- per truth pattern ----------------------------------------------------------------

    def executable(self, truths: np.ndarray) -> np.ndarray:
        """A behavior is executable when none of its preconditions is false."""
        true_pre = _sum_by(self.precondition_behavior, truths.astype(np.float64)[self.precondition_sensor],
                           self.n_behaviors)
        return true_pre == self.n_preconditions

    def links(self, truths: np.ndarray) -> TickLinks:
        """The links and Δ1 for one sensor-truth pattern (``truths``: bool[S]), each part by
        the function of the rule's kind of term (`SENSOR_DRIVES`, `PAIR_WEIGHTS`,
        `CONFLICTS`).

        Every static pair is kept, an inactive one with weight 0: masking the edge lists
        every tick cost more than the zero terms (which leave every sum unchanged, to the
        bit) cost in the rounds.
        """
        true = truths.astype(self.dtype)     # 0/1: counts of them are exact in float64 sums
        true_pre = _sum_by(self.precondition_behavior, true[self.precondition_sensor], self.n_behaviors)
        executable = true_pre == self.n_preconditions
        state_drive = self._sensor_drive(self, true, true_pre)
        weights = self._pair_weights(self, true, 1.0 - true, executable)
        return self._conflicts(self, executable, state_drive, weights)

    # --- per tick and per round -----------------------------------------------------------

    def wanted(self, goals: np.ndarray) -> np.ndarray:
        """The goals' drive (spec/semantics.md section 2, step 3): G, with 1 for each
        permanent goal."""
        if not self.permanent_goals:
            return goals
        want = np.array(goals, dtype=self.dtype)
        want[list(self.permanent_goals)] = 1.0
        return want

    def goal_drive(self, goals: np.ndarray) -> np.ndarray:
        """Δ2: gain from the goals a behavior adds, loss for the goals it deletes, by the
        rule's kind of goal loss (`GOAL_DRIVES`).  W is the goal's drive (`wanted`): G, or 1
        for a permanent goal."""
        return self._goal_drive(self, goals)

    def internal(self, activation: np.ndarray, links: TickLinks) -> np.ndarray:
        """Δ3: what the other behaviors' activations ``activation`` spread into each behavior."""
        B = self.n_behaviors
        delta = self.sum_real(links.target, links.weight * activation[links.source], B)
        if len(links.inhibitor):
            giver = activation[links.inhibitor]
            holder = activation[links.inhibited]
            taken = np.minimum(giver * links.inhibit_weight, holder)
            taken[links.inhibit_mutual & (giver < holder - TIE_TOLERANCE * holder)] = 0.0
            delta -= self.sum_real(links.inhibited, taken, B)
        return delta


# --- the kinds of terms, one function each, keyed by the names the rules use (`bndsl.rules.Rule`)

def _count_drive(t: Topology, true: np.ndarray, true_pre: np.ndarray) -> np.ndarray:
    """Δ1 = φ · the number of true preconditions."""
    return t.phi * true_pre.astype(t.dtype)


def _weighted_drive(t: Topology, true: np.ndarray, true_pre: np.ndarray) -> np.ndarray:
    """Δ1 = the sum of the true preconditions' weights."""
    return t.sum_real(t.precondition_behavior, true[t.precondition_sensor] * t.precondition_weight, t.n_behaviors)


SENSOR_DRIVES = {"count": _count_drive, "weighted": _weighted_drive}


@dataclass(frozen=True)
class PairWeights:
    """One tick's weight per enabling pair (backward: holder into adder; forward: adder
    into holder) and per conflicting pair (``take``, and whether its link is active)."""

    backward: np.ndarray
    forward: np.ndarray
    take: np.ndarray
    conflicting: np.ndarray


def _pairs_once(t: Topology, true: np.ndarray, false: np.ndarray, executable: np.ndarray) -> PairWeights:
    """A pair's link counts once: its first shared sensor's weight while any sensor counts."""
    backward = (_sum_by(t.enabling_entry_pair, false[t.enabling_entry_sensor], t.n_enabling) > 0).astype(t.dtype)
    forward = backward * executable[t.enabling_other] * t.forward_pair_weight
    if t.backward_pair_weight != 1.0:
        backward *= t.backward_pair_weight
    conflicting = _sum_by(t.conflicting_entry_pair, true[t.conflicting_entry_sensor], t.n_conflicting) > 0
    return PairWeights(backward, forward, np.where(conflicting, t.conflict_pair_weight, t.zero), conflicting)


def _pairs_per_sensor(t: Topology, true: np.ndarray, false: np.ndarray, executable: np.ndarray) -> PairWeights:
    """A pair's link weighs the sum of the weights of its shared sensors that count."""
    backward = t.sum_real(t.enabling_entry_pair, false[t.enabling_entry_sensor] * t.backward_entry_weight,
                          t.n_enabling)
    forward = t.sum_real(t.enabling_entry_pair, false[t.enabling_entry_sensor] * t.forward_entry_weight,
                         t.n_enabling) * executable[t.enabling_other]
    take = t.sum_real(t.conflicting_entry_pair, true[t.conflicting_entry_sensor] * t.conflict_entry_weight,
                      t.n_conflicting)
    return PairWeights(backward, forward, take, take != 0.0)


PAIR_WEIGHTS = {"once": _pairs_once, "per_sensor": _pairs_per_sensor}


def _linear_conflicts(t: Topology, executable: np.ndarray, state_drive: np.ndarray, w: PairWeights) -> TickLinks:
    """A conflictor link adds −weight · a(holder) to the deleter: one more linear edge."""
    weight = np.concatenate([w.backward, w.forward, np.where(w.conflicting, -w.take, t.zero)])
    return TickLinks(executable, state_drive, t.link_source, t.link_target, weight)


def _stronger_takes(t: Topology, executable: np.ndarray, state_drive: np.ndarray, w: PairWeights) -> TickLinks:
    """The deleter loses min(a(holder) · weight, a(deleter)), nothing when the link is
    mutual and the holder is the weaker: nonlinear, so its own lists."""
    weight = np.concatenate([w.backward, w.forward])
    take = w.take
    if t.n_conflicting:
        mutual = (t.conflicting_reverse >= 0) & (take[np.maximum(t.conflicting_reverse, 0)] > 0)
    else:
        mutual = take > 0
    return TickLinks(executable, state_drive, t.link_source, t.link_target, weight,
                     t.conflicting_holder, t.conflicting_other, take, mutual)


CONFLICTS = {"linear": _linear_conflicts, "stronger_takes": _stronger_takes}


def _goals_wanted(t: Topology, goals: np.ndarray) -> np.ndarray:
    """mkc: γ·W(g) per added goal, −δ·W(g) per deleted goal, in one sum (a goal still
    wanted pushes away behaviors that would undo it)."""
    return t.sum_real(t.goal_entry_behavior, t.goal_entry_weight * t.wanted(goals)[t.goal_entry_goal], t.n_behaviors)


def _goals_achieved(t: Topology, goals: np.ndarray) -> np.ndarray:
    """maes89: γ·W(g)/#A(g)/#a(b) per added goal, −δ·(1 − G(g))/#U(g)/#d(b) per deleted
    goal (achieved goals are protected)."""
    gain = t.sum_real(t.added_goal_behavior, t.added_goal_weight * t.wanted(goals)[t.added_goal], t.n_behaviors)
    loss = t.sum_real(t.deleted_goal_behavior, t.deleted_goal_weight * (1.0 - goals[t.deleted_goal]), t.n_behaviors)
    return gain - loss


GOAL_DRIVES = {"wanted": _goals_wanted, "achieved": _goals_achieved}
