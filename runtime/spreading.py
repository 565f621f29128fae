"""The spreading rules' kinds of terms as array operations over link lists.

A behavior network's links are static *pairs* of behaviors that share a proposition
(precondition of one and add or delete entry of the other); whether a pair's link is
*active* depends only on the truth of its shared propositions.  So the structure is built
once (`Topology`), the links active for one sensor-truth pattern are derived once per
pattern (`TickLinks`, cached by the interpreter), and every round of spreading is a few
vectorized operations over the active edges: ``bincount(dst, w * a[src])``.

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

from bndsl import ir, linkplan, rules
from bndsl.runtime.selection import TIE_TOLERANCE

RULES = rules.NAMES

_EMPTY_I = np.zeros(0, dtype=np.intp)
_EMPTY_F = np.zeros(0, dtype=np.float64)


def _sum_by(index: np.ndarray, weights: np.ndarray, length: int) -> np.ndarray:
    """float64[length]: ``weights`` summed by ``index`` (`np.bincount`, which returns
    int64 for an empty index; the spreading arithmetic needs floats throughout)."""
    if len(index):
        return np.bincount(index, weights=weights, minlength=length)
    return np.zeros(length)


def _array(values, dtype=np.intp) -> np.ndarray:
    return np.array(values, dtype=dtype) if len(values) else np.zeros(0, dtype=dtype)


@dataclass(frozen=True, eq=False)
class TickLinks:
    """Everything of one tick's spreading that depends only on the sensor truths.

    ``state_drive`` is Δ1 (φ per true precondition; divided by sharing in maes89).
    ``src``/``dst``/``weight`` are the linear links (predecessor, successor and, in mkc,
    conflictor; weight 0 when inactive); Δ3 of the linear part is ``Σ weight * a[src]``
    into ``dst``.
    ``inhibitor``/``inhibited``/``inhibit_*`` are maes89's conflictor links, nonlinear in a
    (empty for mkc): the inhibitor takes ``min(a[inhibitor] * weight, a[inhibited])``,
    nothing when the link is mutual and the inhibitor is weaker by more than the tie
    tolerance.
    """

    executable: np.ndarray
    state_drive: np.ndarray
    src: np.ndarray
    dst: np.ndarray
    weight: np.ndarray
    inhibitor: np.ndarray = field(default_factory=lambda: _EMPTY_I)
    inhibited: np.ndarray = field(default_factory=lambda: _EMPTY_I)
    inhibit_weight: np.ndarray = field(default_factory=lambda: _EMPTY_F)
    inhibit_mutual: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=bool))


class Topology:
    """The static link structure of one network under one rule, built once from the link
    plan (`bndsl.linkplan`) and the rule's weights (`bndsl.rules`).

    Entries are unique per behavior (a proposition listed twice counts once).
    """

    def __init__(self, network: ir.Network, rule: str):
        self.spec = spec = rules.get(rule)
        self.rule = spec.name
        p = network.params
        self.phi, self.gamma, self.delta = float(p.phi), float(p.gamma), float(p.delta)
        self.plan = plan = linkplan.derive(network)
        self.n_behaviors = B = plan.n_behaviors
        self.n_sensors = plan.n_sensors
        self.n_goals = plan.n_goals
        self.permanent_goals = plan.permanent_goals
        self.pre_b, self.pre_s = map(_array, linkplan.entries(plan.pre))
        self.addg_b, self.addg_g = map(_array, linkplan.entries(plan.add_goals))
        self.delg_b, self.delg_g = map(_array, linkplan.entries(plan.del_goals))
        # Enabling pairs (holder, adder): pre(holder) ∩ add(adder); the predecessor link
        # runs holder -> adder, the successor link adder -> holder.
        self.pa_need = _array([q.holder for q in plan.enabling])
        self.pa_give = _array([q.other for q in plan.enabling])
        self.pa_entry_pair, self.pa_entry_prop = map(_array, linkplan.pair_entries(plan.enabling))
        # Conflicting pairs (holder, deleter): pre(holder) ∩ del(deleter).
        self.pd_need = _array([q.holder for q in plan.conflicting])
        self.pd_give = _array([q.other for q in plan.conflicting])
        self.pd_entry_pair, self.pd_entry_prop = map(_array, linkplan.pair_entries(plan.conflicting))
        self.pd_reverse = _array(plan.conflict_reverse)
        self.pa_first = _array(linkplan.first_entries(plan.enabling))
        self.pd_first = _array(linkplan.first_entries(plan.conflicting))
        self.n_pa, self.n_pd = len(self.pa_need), len(self.pd_need)
        self.n_pre = np.bincount(self.pre_b, minlength=B).astype(np.float64)
        weights = spec.weights(plan, p)
        self.pre_w = _array(weights.pre, np.float64)
        self.addg_w = _array(weights.add_goal, np.float64)
        self.delg_w = _array(weights.del_goal, np.float64)
        self.bw_entry_w = _array(weights.backward, np.float64)
        self.fw_entry_w = _array(weights.forward, np.float64)
        self.cf_entry_w = _array(weights.conflict, np.float64)
        # a rule weighing a pair once has one weight per kind of link (`Rule.pair_weight`)
        self.bw_once = float(self.bw_entry_w[0]) if len(self.bw_entry_w) else 1.0
        self.fw_once = float(self.fw_entry_w[0]) if len(self.fw_entry_w) else 0.0
        self.cf_once = float(self.cf_entry_w[0]) if len(self.cf_entry_w) else 0.0
        self.linear_conflicts = spec.conflict == "linear"
        # Static edges, in the order of spec/semantics.md section 3: predecessor links
        # (holder -> adder), successor links (adder -> holder), then linear conflictors.
        sources = [self.pa_need, self.pa_give] + ([self.pd_need] if self.linear_conflicts else [])
        targets = [self.pa_give, self.pa_need] + ([self.pd_give] if self.linear_conflicts else [])
        self.edge_src = np.concatenate(sources)
        self.edge_dst = np.concatenate(targets)
        if spec.goal_loss == "wanted":   # one sum: gains, then the losses as negative weights
            self.goal_b = np.concatenate([self.addg_b, self.delg_b])
            self.goal_g = np.concatenate([self.addg_g, self.delg_g])
            self.goal_w = np.concatenate([self.addg_w, -self.delg_w])

    # --- per truth pattern ----------------------------------------------------------------

    def executable(self, truths: np.ndarray) -> np.ndarray:
        """A behavior is executable when none of its preconditions is false."""
        return _sum_by(self.pre_b, truths.astype(np.float64)[self.pre_s], self.n_behaviors) == self.n_pre

    def links(self, truths: np.ndarray) -> TickLinks:
        """The links and Δ1 for one sensor-truth pattern (``truths``: bool[S]).

        Every static pair is kept, an inactive one with weight 0: masking the edge lists
        every tick cost more than the zero terms (which leave every sum unchanged, to the
        bit) cost in the rounds.
        """
        B = self.n_behaviors
        spec = self.spec
        true = truths.astype(np.float64)
        false = 1.0 - true
        true_pre = _sum_by(self.pre_b, true[self.pre_s], B)
        executable = true_pre == self.n_pre
        if spec.sensor_drive == "count":
            state_drive = self.phi * true_pre
        else:
            state_drive = _sum_by(self.pre_b, true[self.pre_s] * self.pre_w, B)
        if spec.pair_weight == "once":
            # a pair's link counts once: its first shared sensor's weight while any counts
            backward = (_sum_by(self.pa_entry_pair, false[self.pa_entry_prop], self.n_pa) > 0).astype(np.float64)
            forward = backward * executable[self.pa_give] * self.fw_once
            if self.bw_once != 1.0:
                backward *= self.bw_once
            conflicting = _sum_by(self.pd_entry_pair, true[self.pd_entry_prop], self.n_pd) > 0
            if self.linear_conflicts:
                weight = np.concatenate([backward, forward, np.where(conflicting, -self.cf_once, 0.0)])
                return TickLinks(executable, state_drive, self.edge_src, self.edge_dst, weight)
            take = np.where(conflicting, self.cf_once, 0.0)
        else:
            backward = _sum_by(self.pa_entry_pair, false[self.pa_entry_prop] * self.bw_entry_w, self.n_pa)
            forward = _sum_by(self.pa_entry_pair, false[self.pa_entry_prop] * self.fw_entry_w,
                              self.n_pa) * executable[self.pa_give]
            take = _sum_by(self.pd_entry_pair, true[self.pd_entry_prop] * self.cf_entry_w, self.n_pd)
            conflicting = take != 0.0
        if self.linear_conflicts:
            weight = np.concatenate([backward, forward, np.where(conflicting, -take, 0.0)])
            return TickLinks(executable, state_drive, self.edge_src, self.edge_dst, weight)
        weight = np.concatenate([backward, forward])
        mutual = (self.pd_reverse >= 0) & (take[np.maximum(self.pd_reverse, 0)] > 0) if self.n_pd else take > 0
        return TickLinks(executable, state_drive, self.edge_src, self.edge_dst, weight,
                         self.pd_need, self.pd_give, take, mutual)

    # --- per tick and per round -----------------------------------------------------------

    def wanted(self, goals: np.ndarray) -> np.ndarray:
        """The goals' drive (`linkplan.wanted`): G, with 1 for each permanent goal."""
        if not self.permanent_goals:
            return goals
        want = np.array(goals, dtype=np.float64)
        want[list(self.permanent_goals)] = 1.0
        return want

    def goal_drive(self, goals: np.ndarray) -> np.ndarray:
        """Δ2: gain from the goals a behavior adds, loss for the goals it deletes.

        mkc: γ·W(g) per added goal, −δ·W(g) per deleted goal (a goal still wanted
        pushes away behaviors that would undo it).  maes89: γ·W(g)/#A(g)/#a(b) per added
        goal, −δ·(1 − G(g))/#U(g)/#d(b) per deleted goal (achieved goals are protected).
        W is the goal's drive (`wanted`): G, or 1 for a permanent goal.
        """
        B = self.n_behaviors
        want = self.wanted(goals)
        if self.spec.goal_loss == "wanted":
            return _sum_by(self.goal_b, self.goal_w * want[self.goal_g], B)
        gain = _sum_by(self.addg_b, self.addg_w * want[self.addg_g], B)
        loss = _sum_by(self.delg_b, self.delg_w * (1.0 - goals[self.delg_g]), B)
        return gain - loss

    def internal(self, activation: np.ndarray, links: TickLinks) -> np.ndarray:
        """Δ3: what the other behaviors' activations ``activation`` spread into each behavior."""
        B = self.n_behaviors
        delta = _sum_by(links.dst, links.weight * activation[links.src], B)
        if len(links.inhibitor):
            giver = activation[links.inhibitor]
            holder = activation[links.inhibited]
            taken = np.minimum(giver * links.inhibit_weight, holder)
            taken[links.inhibit_mutual & (giver < holder - TIE_TOLERANCE * holder)] = 0.0
            delta -= _sum_by(links.inhibited, taken, B)
        return delta
