"""Print a generated `ir.Network` as `.bn` source (tests only).

Lets the property tests generate *programs*: a network from `strategies.networks` is
printed, parsed and checked by the real front end, and must then behave exactly as the
IR it came from.  Everything is parenthesised, so the printer never depends on
precedence; constants the lexer cannot write (inf, nan, negatives) are written as
expressions the checker folds back to them.
"""

from __future__ import annotations

import math

from bndsl import ir


class NotPrintable(Exception):
    """The network uses something `.bn` cannot say (e.g. a name in both add and del)."""


def real(value: float) -> str:
    if value != value:
        return "(1e308 * 10 - 1e308 * 10)"
    if value == math.inf:
        return "(1e308 * 10)"
    if value == -math.inf:
        return "(-(1e308 * 10))"
    if math.copysign(1.0, value) < 0:
        return f"(-{repr(-value)})"
    return repr(float(value))


def expr(e: ir.Expr, network: ir.Network) -> str:
    if isinstance(e, ir.Const):
        if e.type.base == ir.BOOL:
            return "true" if e.value else "false"
        return real(float(e.value))
    if isinstance(e, ir.InputRef):
        return network.inputs[e.index].name
    if isinstance(e, ir.InputElem):
        return f"{network.inputs[e.index].name}[{e.element}]"
    if isinstance(e, ir.SensorRef):
        return network.sensors[e.index].name
    if isinstance(e, ir.Unary):
        return f"(-{expr(e.operand, network)})" if e.op == "-" else f"(not {expr(e.operand, network)})"
    if isinstance(e, ir.Binary):
        return f"({expr(e.left, network)} {e.op} {expr(e.right, network)})"
    if isinstance(e, ir.IfElse):
        return f"(if {expr(e.cond, network)} then {expr(e.then, network)} else {expr(e.otherwise, network)})"
    if isinstance(e, ir.Call):
        return f"{e.func}({', '.join(expr(a, network) for a in e.args)})"
    raise TypeError(e)


def source(network: ir.Network) -> str:
    """The program text of ``network``; raises `NotPrintable`."""
    p = network.params
    lines = [f"network {network.name}", "params {",
             f"    phi = {p.phi!r}  gamma = {p.gamma!r}  delta = {p.delta!r}  theta = {p.theta!r}  pi = {p.pi!r}",
             f"    rule = {p.rule}  max_rounds = {p.max_rounds}",
             f"    reset_theta = {str(p.reset_theta).lower()}  reset_winner = {str(p.reset_winner).lower()}",
             "}"]
    for i in network.inputs:
        size = f"[{i.type.size}]" if i.type.is_array else ""
        lines.append(f"input {i.name}{size} : {i.type.base}")
    for o in network.outputs:
        default = ("true" if o.default else "false") if o.type.base == ir.BOOL else real(float(o.default))
        lines.append(f"output {o.name} : {o.type.base} = {default}")
    for s in network.sensors:
        lines.append(f"sensor {s.name}" if s.is_state else f"sensor {s.name} = {expr(s.expr, network)}")
    goal_names = []
    for g in network.goals:
        if g.sensor is None:
            name = g.name
            lines.append(f"goal {name} = {expr(g.expr, network)}")
        else:
            name = network.sensors[g.sensor].name
            lines.append(f"goal {name}" + (" permanent" if g.permanent else ""))
        goal_names.append(name)
    if len(set(goal_names)) != len(goal_names):
        raise NotPrintable("two goals name the same sensor")
    for b in network.behaviors:
        adds = [network.sensors[i].name for i in b.add_sensors]
        adds += [goal_names[j] for j in b.add_goals if goal_names[j] not in adds]
        dels = [network.sensors[i].name for i in b.del_sensors]
        dels += [goal_names[j] for j in b.del_goals if goal_names[j] not in dels]
        if set(adds) & set(dels):
            raise NotPrintable("a name in both add and del")
        body = []
        if b.pre:
            body.append("pre " + ", ".join(network.sensors[i].name for i in b.pre))
        if adds:
            body.append("add " + ", ".join(adds))
        if dels:
            body.append("del " + ", ".join(dels))
        if b.actions:
            body.append("do { " + "  ".join(f"{network.outputs[a.output].name} = {expr(a.expr, network)}"
                                            for a in b.actions) + " }")
        lines.append(f"behavior {b.name} {{")
        lines.extend(f"    {line}" for line in body)
        lines.append("}")
    held = [(s.name, c) for s, c in zip(network.sensors, network.init) if c]
    if held:
        lines.append("init { " + ", ".join(name if c == 1 else f"{name} * {c}" for name, c in held) + " }")
    return "\n".join(lines) + "\n"
