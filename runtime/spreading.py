"""The spreading rules of both dialects as array operations over link lists.

A behavior network's links are static *pairs* of behaviors that share a proposition
(precondition of one and add or delete entry of the other); whether a pair's link is
*active* depends only on the truth of its shared propositions.  So the structure is built
once (`Topology`), the links active for one sensor-truth pattern are derived once per
pattern (`TickLinks`, cached by the interpreter), and every round of spreading is a few
vectorized operations over the active edges: ``bincount(dst, w * a[src])``.

Edge lists rather than dense B x B matrices because a network of 10,000 behaviors has
about 45,000 pairs but 10^8 matrix entries, and because small networks gain nothing from
a matrix product over a `bincount` of a handful of edges.

Symbols (DESIGN.md section 3; `spec/semantics.md` is the full statement):
φ (phi) gain from a true precondition, γ (gamma) gain from a goal, δ (delta) loss from a
conflictor or a goal the behavior would undo, a the activation vector of the previous
round.  `mkc` is the paper's rule (Min, Kim & Cho), `maes89` Maes's original, where every
input is divided by the number of behaviors sharing the proposition and by the size of
the receiving list, achieved goals are protected, and of two mutually conflicting
behaviors only the stronger inhibits the other.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from bndsl import ir

RULES = ("mkc", "maes89")

TIE_TOLERANCE = 1e-9
"""Relative tolerance of every equality the rules test: the winner's tie (kernels) and
maes89's "the weaker of two mutual conflictors does not inhibit" -- so that symmetric
behaviors stay symmetric whatever order a backend adds in."""

_EMPTY_I = np.zeros(0, dtype=np.intp)
_EMPTY_F = np.zeros(0, dtype=np.float64)


def _sum_by(index: np.ndarray, weights: np.ndarray, length: int) -> np.ndarray:
    """float64[length]: ``weights`` summed by ``index`` (`np.bincount`, which returns
    int64 for an empty index; the spreading arithmetic needs floats throughout)."""
    if len(index):
        return np.bincount(index, weights=weights, minlength=length)
    return np.zeros(length)


def _entries(lists: list[tuple[int, ...]]) -> tuple[np.ndarray, np.ndarray]:
    """(owner index, item index) arrays of every entry of ``lists`` (duplicates removed)."""
    owners: list[int] = []
    items: list[int] = []
    for owner, entries in enumerate(lists):
        for item in sorted(set(entries)):
            owners.append(owner)
            items.append(item)
    return np.array(owners, dtype=np.intp), np.array(items, dtype=np.intp)


def _pairs(need_b: np.ndarray, need_p: np.ndarray, give_b: np.ndarray, give_p: np.ndarray,
           n_props: int):
    """Pairs (needer, giver), needer != giver, sharing a proposition: needer has it as a
    precondition, giver in its add (or delete) list.

    Returns ``(pair_needer, pair_giver, entry_pair, entry_prop)``: one row per pair in
    (needer, giver) order, and one entry per shared proposition of each pair.
    """
    givers_of: list[list[int]] = [[] for _ in range(n_props)]
    for b, p in zip(give_b.tolist(), give_p.tolist()):
        givers_of[p].append(b)
    shared: dict[tuple[int, int], list[int]] = {}
    for c, p in zip(need_b.tolist(), need_p.tolist()):
        for b in givers_of[p]:
            if b != c:
                shared.setdefault((c, b), []).append(p)
    keys = sorted(shared)
    entry_pair: list[int] = []
    entry_prop: list[int] = []
    for index, key in enumerate(keys):
        for p in sorted(shared[key]):
            entry_pair.append(index)
            entry_prop.append(p)
    pair_c = np.array([k[0] for k in keys], dtype=np.intp)
    pair_b = np.array([k[1] for k in keys], dtype=np.intp)
    return pair_c, pair_b, np.array(entry_pair, dtype=np.intp), np.array(entry_prop, dtype=np.intp)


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
    """The static link structure of one network under one rule, built once.

    Entries are unique per behavior (a proposition listed twice counts once).
    """

    def __init__(self, network: ir.Network, rule: str):
        if rule not in RULES:
            raise ValueError(f"unknown rule `{rule}` (expected one of {', '.join(RULES)})")
        p = network.params
        self.rule = rule
        self.phi, self.gamma, self.delta = float(p.phi), float(p.gamma), float(p.delta)
        behaviors = network.behaviors
        self.n_behaviors = B = len(behaviors)
        self.n_sensors = S = len(network.sensors)
        self.n_goals = len(network.goals)
        self.pre_b, self.pre_s = _entries([b.pre for b in behaviors])
        self.adds_b, self.adds_s = _entries([b.add_sensors for b in behaviors])
        self.dels_b, self.dels_s = _entries([b.del_sensors for b in behaviors])
        self.addg_b, self.addg_g = _entries([b.add_goals for b in behaviors])
        self.delg_b, self.delg_g = _entries([b.del_goals for b in behaviors])
        # Predecessor pairs (p, q): pre(p) ∩ add(q); the same pairs reversed are successor links.
        self.pa_need, self.pa_give, self.pa_entry_pair, self.pa_entry_prop = _pairs(
            self.pre_b, self.pre_s, self.adds_b, self.adds_s, S)
        # Conflictor pairs (c, b): pre(c) ∩ del(b).
        self.pd_need, self.pd_give, self.pd_entry_pair, self.pd_entry_prop = _pairs(
            self.pre_b, self.pre_s, self.dels_b, self.dels_s, S)
        self.n_pa, self.n_pd = len(self.pa_need), len(self.pd_need)
        self.n_pre = np.bincount(self.pre_b, minlength=B).astype(np.float64)
        # Static edges, in the order of spec/semantics.md section 3: predecessor links
        # (needer -> giver), successor links (giver -> needer), then mkc's conflictors.
        sources = [self.pa_need, self.pa_give] + ([self.pd_need] if rule == "mkc" else [])
        targets = [self.pa_give, self.pa_need] + ([self.pd_give] if rule == "mkc" else [])
        self.edge_src = np.concatenate(sources)
        self.edge_dst = np.concatenate(targets)
        if rule == "mkc":
            self.goal_b = np.concatenate([self.addg_b, self.delg_b])
            self.goal_g = np.concatenate([self.addg_g, self.delg_g])
            self.goal_w = np.concatenate([np.full(len(self.addg_b), self.gamma),
                                          np.full(len(self.delg_b), -self.delta)])
        else:
            self._maes_weights(network)

    def _maes_weights(self, network: ir.Network) -> None:
        """Maes's divisors: #M(p) behaviors needing p, #A(p) adding, #U(p) deleting it, and
        the receiver's list sizes #c, #a, #d (a goal that names a sensor is one proposition)."""
        B, S, G = self.n_behaviors, self.n_sensors, self.n_goals
        phi, gamma, delta = self.phi, self.gamma, self.delta

        def list_size(sensors_b, sensors_s, goals_b, goals_g):
            size = np.bincount(sensors_b, minlength=B).astype(np.float64)
            listed = set(zip(sensors_b.tolist(), sensors_s.tolist()))
            extra = np.ones(len(goals_b))
            for i, (b, g) in enumerate(zip(goals_b.tolist(), goals_g.tolist())):
                if (b, network.goals[g].sensor) in listed:
                    extra[i] = 0.0  # the same proposition, already counted as a sensor entry
            return size + _sum_by(goals_b, extra, B)

        n_pre = self.n_pre
        n_add = list_size(self.adds_b, self.adds_s, self.addg_b, self.addg_g)
        n_del = list_size(self.dels_b, self.dels_s, self.delg_b, self.delg_g)
        needers = np.bincount(self.pre_s, minlength=S).astype(np.float64)      # #M(p)
        adders = np.bincount(self.adds_s, minlength=S).astype(np.float64)      # #A(p)
        deleters = np.bincount(self.dels_s, minlength=S).astype(np.float64)    # #U(p)
        goal_adders = np.bincount(self.addg_g, minlength=G).astype(np.float64)
        goal_deleters = np.bincount(self.delg_g, minlength=G).astype(np.float64)
        self.pre_w = phi / needers[self.pre_s] / n_pre[self.pre_b]
        self.addg_w = gamma / goal_adders[self.addg_g] / n_add[self.addg_b]
        self.delg_w = delta / goal_deleters[self.delg_g] / n_del[self.delg_b]
        # Backward p -> q through false x in pre(p) ∩ add(q): a(p) / #A(x) / #a(q).
        q = self.pa_give[self.pa_entry_pair]
        x = self.pa_entry_prop
        self.bw_entry_w = 1.0 / adders[x] / n_add[q]
        # Forward q -> p (q executable) through the same x: a(q) (φ/γ) / #M(x) / #c(p).
        pn = self.pa_need[self.pa_entry_pair]
        self.fw_entry_w = (phi / gamma) / needers[x] / n_pre[pn]
        # Conflictor c takes from b through true x in pre(c) ∩ del(b): a(c) (δ/γ) / #U(x) / #d(b).
        b = self.pd_give[self.pd_entry_pair]
        self.cf_entry_w = (delta / gamma) / deleters[self.pd_entry_prop] / n_del[b]
        index = {(int(c), int(g)): i for i, (c, g) in enumerate(zip(self.pd_need, self.pd_give))}
        self.pd_reverse = np.array([index.get((int(g), int(c)), -1) for c, g in zip(self.pd_need, self.pd_give)],
                                   dtype=np.intp)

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
        true = truths.astype(np.float64)
        false = 1.0 - true
        true_pre = _sum_by(self.pre_b, true[self.pre_s], B)
        executable = true_pre == self.n_pre
        if self.rule == "mkc":
            state_drive = self.phi * true_pre
            pa = (_sum_by(self.pa_entry_pair, false[self.pa_entry_prop], self.n_pa) > 0).astype(np.float64)
            pd = _sum_by(self.pd_entry_pair, true[self.pd_entry_prop], self.n_pd) > 0
            weight = np.concatenate([pa, pa * executable[self.pa_give] * (self.phi / self.gamma),
                                     np.where(pd, -self.delta / self.gamma, 0.0)])
            return TickLinks(executable, state_drive, self.edge_src, self.edge_dst, weight)
        state_drive = _sum_by(self.pre_b, true[self.pre_s] * self.pre_w, B)
        backward = _sum_by(self.pa_entry_pair, false[self.pa_entry_prop] * self.bw_entry_w, self.n_pa)
        forward = _sum_by(self.pa_entry_pair, false[self.pa_entry_prop] * self.fw_entry_w,
                          self.n_pa) * executable[self.pa_give]
        weight = np.concatenate([backward, forward])
        take = _sum_by(self.pd_entry_pair, true[self.pd_entry_prop] * self.cf_entry_w, self.n_pd)
        mutual = (self.pd_reverse >= 0) & (take[np.maximum(self.pd_reverse, 0)] > 0) if self.n_pd else take > 0
        return TickLinks(executable, state_drive, self.edge_src, self.edge_dst, weight,
                         self.pd_need, self.pd_give, take, mutual)

    # --- per tick and per round -----------------------------------------------------------

    def goal_drive(self, goals: np.ndarray) -> np.ndarray:
        """Δ2: gain from the goals a behavior adds, loss for the goals it deletes.

        mkc: γ·G(g) per added goal, −δ·G(g) per deleted goal (a goal still wanted
        pushes away behaviors that would undo it).  maes89: γ·G(g)/#A(g)/#a(b) per added
        goal, −δ·(1 − G(g))/#U(g)/#d(b) per deleted goal (achieved goals are protected).
        """
        B = self.n_behaviors
        if self.rule == "mkc":
            return _sum_by(self.goal_b, self.goal_w * goals[self.goal_g], B)
        gain = _sum_by(self.addg_b, self.addg_w * goals[self.addg_g], B)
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
