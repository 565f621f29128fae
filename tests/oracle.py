"""The scalar reference implementation of spec/semantics.md: readable, slow, tests only.

Every rule is written as the spec states it -- loops over behaviors, pairs and shared
propositions, a tree-walking expression evaluator -- and shares no code with
`runtime`, so agreement between the two is evidence for both.  The benchmark also
times it (the ">= 50x the oracle" target).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from bndsl import ir

TIE = 1e-9


def _div(a: float, b: float) -> float:
    if b == 0.0:
        if a != a or a == 0.0:
            return math.nan
        return math.inf if (a > 0) == (math.copysign(1.0, b) > 0) else -math.inf
    return a / b


def _pick_min(values):
    best = values[0]
    for x in values[1:]:
        if x < best or best != best:
            best = x
    return best


def _pick_max(values):
    best = values[0]
    for x in values[1:]:
        if x > best or best != best:
            best = x
    return best


def evaluate(expr: ir.Expr, inputs: list, truths: list[bool]):
    """Walk ``expr``; ``inputs`` by index (lists for arrays), ``truths`` by sensor index."""
    if isinstance(expr, ir.Const):
        return expr.value
    if isinstance(expr, ir.InputRef):
        return inputs[expr.index]
    if isinstance(expr, ir.InputElem):
        return inputs[expr.index][expr.element]
    if isinstance(expr, ir.SensorRef):
        return truths[expr.index]
    if isinstance(expr, ir.Unary):
        x = evaluate(expr.operand, inputs, truths)
        return -x if expr.op == "-" else (not x)
    if isinstance(expr, ir.Binary):
        a = evaluate(expr.left, inputs, truths)
        b = evaluate(expr.right, inputs, truths)
        op = expr.op
        if op == "+":
            return a + b
        if op == "-":
            return a - b
        if op == "*":
            return a * b
        if op == "/":
            return _div(a, b)
        if op == "<":
            return a < b
        if op == "<=":
            return a <= b
        if op == ">":
            return a > b
        if op == ">=":
            return a >= b
        if op == "==":
            return a == b
        if op == "!=":
            return a != b
        if op == "and":
            return bool(a) and bool(b)
        if op == "or":
            return bool(a) or bool(b)
        raise ValueError(op)
    if isinstance(expr, ir.IfElse):
        if evaluate(expr.cond, inputs, truths):
            return evaluate(expr.then, inputs, truths)
        return evaluate(expr.otherwise, inputs, truths)
    if isinstance(expr, ir.Call):
        if len(expr.args) == 1 and expr.args[0].type.is_array:
            values = list(evaluate(expr.args[0], inputs, truths))
        else:
            values = [evaluate(a, inputs, truths) for a in expr.args]
        if expr.func == "abs":
            return abs(values[0])
        if expr.func == "min":
            return _pick_min(values)
        if expr.func == "max":
            return _pick_max(values)
        if expr.func == "sum":
            total = 0.0
            for x in values:
                total += float(x)
            return total
        if expr.func == "any":
            return any(values)
        if expr.func == "all":
            return all(values)
    raise TypeError(expr)


def clip(value) -> float:
    x = float(value)
    if x != x or x <= 0.0:
        return 0.0
    return min(x, 1.0)


@dataclass
class OracleState:
    activation: list[float]
    theta: float
    counts: list[int]
    tick: int = 0


@dataclass
class OracleTick:
    tick: int
    theta: float
    rounds: int
    activation: list[float]
    executable: list[bool]
    selected: int | None
    outputs: dict
    truths: list[bool]
    goals: list[float]
    thetas: list[float] = field(default_factory=list)   # threshold of every round, in order


class Oracle:
    def __init__(self, network: ir.Network, rule: str | None = None):
        self.net = network
        self.p = network.params
        self.rule = rule or network.params.rule

    def initial_state(self) -> OracleState:
        return OracleState([0.0] * len(self.net.behaviors), float(self.p.theta), list(self.net.init))

    # -- sensors, goals ----------------------------------------------------------------
    def sensors_and_goals(self, inputs: dict, counts: list[int]):
        net = self.net
        values = [inputs[i.name] for i in net.inputs]
        truths = [c > 0 for c in counts]
        done = [s.is_state for s in net.sensors]
        # evaluate computed sensors until all are done (dependency order by repetition)
        for _ in range(len(net.sensors) + 1):
            for i, s in enumerate(net.sensors):
                if not done[i] and all(done[j] for j in _refs(s.expr)):
                    truths[i] = bool(evaluate(s.expr, values, truths))
                    done[i] = True
        goals = []
        for g in net.goals:
            if g.expr is None:
                goals.append(0.0 if truths[g.sensor] else 1.0)
            else:
                goals.append(clip(evaluate(g.expr, values, truths)))
        return values, truths, goals

    # -- the Δ terms -------------------------------------------------------------------
    def wanted(self, goals: list[float]) -> list[float]:
        """What a goal spreads to the behaviors that add it: G, or 1 for a permanent goal."""
        return [1.0 if g.permanent else v for g, v in zip(self.net.goals, goals)]

    def terms(self, a: list[float], truths: list[bool], goals: list[float]):
        if self.rule == "mkc":
            return self._terms_mkc(a, truths, goals)
        return self._terms_maes(a, truths, goals)

    def executable(self, truths):
        return [all(truths[s] for s in b.pre) for b in self.net.behaviors]

    def _terms_mkc(self, a, truths, goals):
        phi, gamma, delta = self.p.phi, self.p.gamma, self.p.delta
        bs = self.net.behaviors
        exe = self.executable(truths)
        d1, d2, d3 = [], [], []
        for b in bs:
            d1.append(phi * sum(1.0 for s in set(b.pre) if truths[s]))
            want = self.wanted(goals)
            d2.append(gamma * sum(want[g] for g in set(b.add_goals)) - delta * sum(want[g] for g in set(b.del_goals)))
        for bi, b in enumerate(bs):
            total = 0.0
            for ci, c in enumerate(bs):
                if ci == bi:
                    continue
                P = any(not truths[x] and x in b.add_sensors for x in c.pre)
                U = exe[ci] and any(not truths[x] and x in b.pre for x in c.add_sensors)
                C = any(truths[x] and x in b.del_sensors for x in c.pre)
                total += (1.0 if P else 0.0) * a[ci] + (phi / gamma) * (1.0 if U else 0.0) * a[ci] \
                    - (delta / gamma) * (1.0 if C else 0.0) * a[ci]
            d3.append(total)
        return d1, d2, d3

    def _list_size(self, b: ir.Behavior, which: str) -> int:
        sensors = set(b.add_sensors if which == "add" else b.del_sensors)
        goals = set(b.add_goals if which == "add" else b.del_goals)
        return len(sensors) + sum(1 for g in goals if self.net.goals[g].sensor not in sensors)

    def _terms_maes(self, a, truths, goals):
        phi, gamma, delta = self.p.phi, self.p.gamma, self.p.delta
        bs = self.net.behaviors
        exe = self.executable(truths)
        need = lambda x: sum(1 for b in bs if x in b.pre)
        adds = lambda x: sum(1 for b in bs if x in b.add_sensors)
        dels = lambda x: sum(1 for b in bs if x in b.del_sensors)
        gadds = lambda g: sum(1 for b in bs if g in b.add_goals)
        gdels = lambda g: sum(1 for b in bs if g in b.del_goals)
        d1, d2, d3 = [], [], []
        for b in bs:
            d1.append(sum(phi / need(s) / len(set(b.pre)) for s in set(b.pre) if truths[s]))
            gain = sum(gamma * self.wanted(goals)[g] / gadds(g) / self._list_size(b, "add") for g in set(b.add_goals))
            loss = sum(delta * (1.0 - goals[g]) / gdels(g) / self._list_size(b, "del") for g in set(b.del_goals))
            d2.append(gain - loss)

        def conflicts(c, b):   # some true X in pre(c) ∩ del(b)
            return any(truths[x] and x in b.del_sensors for x in c.pre)

        for bi, b in enumerate(bs):
            backward = forward = taken = 0.0
            for ci, c in enumerate(bs):
                if ci == bi:
                    continue
                for x in set(c.pre):
                    if not truths[x] and x in b.add_sensors:
                        backward += a[ci] / adds(x) / self._list_size(b, "add")
                if exe[ci]:
                    for x in set(c.add_sensors):
                        if not truths[x] and x in b.pre:
                            forward += a[ci] * (phi / gamma) / need(x) / len(set(b.pre))
                if conflicts(c, b):
                    if conflicts(b, c) and a[ci] < a[bi] - TIE * a[bi]:
                        continue        # the clearly weaker of two mutual conflictors holds back
                    amount = sum((delta / gamma) / dels(x) / self._list_size(b, "del")
                                 for x in set(c.pre) if truths[x] and x in b.del_sensors)
                    taken += min(a[ci] * amount, a[bi])
            d3.append(backward + forward - taken)
        return d1, d2, d3

    # -- a whole tick ------------------------------------------------------------------
    def round(self, a, truths, goals):
        d1, d2, d3 = self.terms(a, truths, goals)
        new = [max(0.0, (a[i] + (d1[i] + d2[i])) + d3[i]) for i in range(len(a))]
        total = sum(new)
        cap = self.p.pi * len(a)
        if total > cap:
            new = [x * (cap / total) for x in new]
        return new

    def tick(self, state: OracleState, inputs: dict, forced: int | None = None) -> OracleTick:
        counts = list(state.counts)
        for name, value in inputs.items():
            for i, s in enumerate(self.net.sensors):
                if s.is_state and s.name == name:
                    counts[i] = int(value)
        values, truths, goals = self.sensors_and_goals(inputs, counts)
        exe = self.executable(truths)
        a, theta = list(state.activation), state.theta
        winner, thetas = None, []
        for rounds in range(1, self.p.max_rounds + 1):
            a = self.round(a, truths, goals)
            thetas.append(theta)
            candidates = [i for i in range(len(a)) if exe[i] and a[i] > theta]
            if candidates:
                best = max(a[i] for i in candidates)
                winner = next(i for i in candidates if a[i] >= best - TIE * best)
                break
            theta = theta * self.p.theta_decay
        checked = thetas[-1]
        selected = winner if forced is None else forced
        new_a = list(a)
        new_theta = theta
        if selected is not None:
            if self.p.reset_winner:
                new_a[selected] = 0.0
            if self.p.reset_theta:
                new_theta = float(self.p.theta)
        outputs = {o.name: (bool(o.default) if o.type.base == ir.BOOL else float(o.default)) for o in self.net.outputs}
        if selected is not None:
            for assign in self.net.behaviors[selected].actions:
                out = self.net.outputs[assign.output]
                value = evaluate(assign.expr, values, truths)
                outputs[out.name] = bool(value) if out.type.base == ir.BOOL else float(value)
        state.activation, state.theta, state.counts = new_a, new_theta, counts
        state.tick += 1
        return OracleTick(state.tick, checked, rounds, a, exe, selected, outputs, truths, goals, thetas)


def _refs(expr) -> set[int]:
    out: set[int] = set()

    def walk(e):
        if isinstance(e, ir.SensorRef):
            out.add(e.index)
        for name in ("operand", "left", "right", "cond", "then", "otherwise"):
            if hasattr(e, name):
                walk(getattr(e, name))
        if isinstance(e, ir.Call):
            for x in e.args:
                walk(x)

    if expr is not None:
        walk(expr)
    return out
