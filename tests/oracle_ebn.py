"""The scalar reference of rule `ebn` (spec/semantics.md section 14): readable, slow, tests only.

Written from the spec's text with loops over behaviors, goals and the lists themselves
(no link plan, no numpy), sharing with `runtime` only the IR and the expression walker of
`tests/oracle.py`, so agreement with the engine is evidence for both.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from bndsl import ir
from oracle import _refs, clip, evaluate

FLOOR = 0.01
THRESHOLD_FLOOR = 1e-5


@dataclass
class EbnOracleState:
    activation: list[float]
    per_goal: list[list[float]]
    thresholds: list[float]
    counts: list[int]


@dataclass
class EbnOracleTick:
    rounds: int
    activation: list[float]
    executable: list[bool]
    running: list[int]
    thresholds: list[float]
    outputs: dict

    @property
    def selected(self) -> int | None:
        return self.running[0] if self.running else None


class EbnOracle:
    def __init__(self, network: ir.Network):
        self.net = network
        self.p = network.params

    def initial_state(self) -> EbnOracleState:
        B, G = len(self.net.behaviors), len(self.net.goals)
        return EbnOracleState([0.0] * B, [[0.0] * G for _ in range(B)],
                              [float(self.p.theta)] * len(self.net.resources), list(self.net.init))

    def truths(self, values: list, counts: list[int]) -> list:
        net = self.net
        current: list = [c > 0 for c in counts]
        done = [s.is_state for s in net.sensors]
        for _ in range(len(net.sensors) + 1):
            for i, s in enumerate(net.sensors):
                if not done[i] and all(done[j] for j in _refs(s.expr)):
                    value = evaluate(s.expr, values, current)
                    current[i] = clip(value) if s.truth else bool(value)
                    done[i] = True
        return current

    def expectation(self, behavior: ir.Behavior, kind: str, index: int, adds: bool, tau: list[float]) -> float:
        for e in behavior.effects:
            if e.adds == adds and getattr(e, kind) == index:
                return e.prob * (1.0 if e.degree is None else tau[e.degree])
        return 1.0

    def sigma(self, x: float) -> float:
        if not self.p.transfer:
            return x
        return 1.0 / (1.0 + math.exp(self.p.gain * (self.p.sigma - x)))

    def row(self, k: int, tau: list[float], strength: list[float], spread_from: list[list[float]]) -> list[float]:
        """Behavior k's per-goal absmax, over its goal link and then every successor and
        conflictor entry in pair order (holder ascending, then shared sensor)."""
        net, p = self.net, self.p
        me = net.behaviors[k]
        result = []
        for g, goal in enumerate(net.goals):
            candidates = []
            if goal.negated:        # `goal not s`: deleting s achieves it, adding s undoes it
                for e in me.effects:
                    if e.sensor == goal.sensor:
                        gain = -p.delta if e.adds else p.gamma
                        candidates.append((gain * strength[g]) * self.expectation(me, "sensor", e.sensor, e.adds, tau))
            else:
                if g in me.add_goals:
                    candidates.append((p.gamma * strength[g]) * self.expectation(me, "goal", g, True, tau))
                if g in me.del_goals:
                    candidates.append((-p.delta * strength[g]) * self.expectation(me, "goal", g, False, tau))
            for kind in ("successor", "conflictor"):
                for holder, other in enumerate(net.behaviors):
                    if holder == k:
                        continue
                    for s in sorted(set(other.pre)):
                        negated = s in other.pre_negated
                        # the entry of mine that makes the holder's precondition true
                        # (successor) or false (conflictor): add s for `s`, del s for `not s`
                        adds = (kind == "successor") != negated
                        if s not in (me.add_sensors if adds else me.del_sensors):
                            continue
                        ex = self.expectation(me, "sensor", s, adds, tau)
                        a = self.sigma(spread_from[holder][g])
                        truth = 1.0 - tau[s] if negated else tau[s]
                        if kind == "successor":
                            candidates.append(((p.gamma * (1.0 - truth)) * a) * ex)
                        else:
                            candidates.append(((-p.delta * truth) * a) * ex)
            best = 0.0
            for value in candidates:
                if abs(value) > abs(best):
                    best = value
            result.append(best)
        return result

    def tick(self, state: EbnOracleState, inputs: dict) -> EbnOracleTick:
        net, p = self.net, self.p
        values = [inputs[i.name] for i in net.inputs]
        counts = list(state.counts)
        for name, value in inputs.items():
            for i, s in enumerate(net.sensors):
                if s.name == name and s.is_state:
                    counts[i] = int(value)
        current = self.truths(values, counts)
        tau = [float(v) for v in current]
        strength = [g.importance * (1.0 if g.relevance is None else clip(evaluate(g.relevance, values, current)))
                    for g in net.goals]
        executability = []
        for b in net.behaviors:
            e = 1.0
            for s in sorted(set(b.pre)):
                e *= 1.0 - tau[s] if s in b.pre_negated else tau[s]
            executability.append(e)
        activation, per_goal, thresholds = state.activation, state.per_goal, list(state.thresholds)
        running: list[int] = []
        tested = thresholds
        rounds = 0
        for rounds in range(1, p.max_rounds + 1):
            if p.order == "sequential":
                new = [list(r) for r in per_goal]
                for k in range(len(net.behaviors)):
                    new[k] = self.row(k, tau, strength, new)
            else:
                new = [self.row(k, tau, strength, per_goal) for k in range(len(net.behaviors))]
            per_goal = new
            activation = [a * p.beta + sum_left(per_goal[k]) for k, a in enumerate(activation)]
            tested = list(thresholds)
            order = sorted(range(len(net.behaviors)), key=lambda k: (-(executability[k] * activation[k]), k))
            free = [r.units for r in net.resources]
            requested = [False] * len(net.resources)
            running = []
            for k in order:
                v = executability[k] * activation[k]
                ok = v >= FLOOR
                if ok:
                    for r, units in net.behaviors[k].uses:
                        requested[r] = True
                        if v < tested[r] or units > free[r]:
                            ok = False
                            break
                if ok:
                    for r, units in net.behaviors[k].uses:
                        free[r] -= units
                    running.append(k)
                if not p.concurrent:
                    break
            taken = {r for k in running for r, _ in net.behaviors[k].uses}
            thresholds = [float(p.theta) if r in taken else (max(t - p.theta_reduction, THRESHOLD_FLOOR)
                                                             if requested[r] else t)
                          for r, t in enumerate(tested)]
            if running:
                break
        state.activation, state.per_goal, state.thresholds, state.counts = activation, per_goal, thresholds, counts
        outputs = {o.name: o.default for o in net.outputs}
        for k in running:
            for assign in net.behaviors[k].actions:
                output = net.outputs[assign.output]
                value = evaluate(assign.expr, values, current)
                outputs[output.name] = bool(value) if output.type.base == ir.BOOL else float(value)
        return EbnOracleTick(rounds, activation, [e > 0.0 for e in executability], running, tested, outputs)


def sum_left(values: list[float]) -> float:
    total = 0.0
    for v in values:
        total += v
    return total
