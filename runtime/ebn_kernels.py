"""Generated Python for one ebn round of a small network (the `compiled` engine of rule ebn).

The per-goal absmax of spec/semantics.md section 14 written out for one network: one
local per behavior and goal, every link entry a multiplication and a comparison, in the
order the numpy engine (`bndsl.runtime.ebn.goal_activations`) and the scalar reference
use, so all give the same bits.  Small networks spend their time in numpy's per-call
overhead, not in arithmetic; the written-out round avoids it, as `runtime.kernels` does
for the threshold loop.
"""

from __future__ import annotations

import math
from typing import Callable

from bndsl.runtime.expressions import real_literal


def _transfer_code(value: str, gain: float, sigma: float) -> str:
    return f"(1.0 / (1.0 + _exp({real_literal(gain)} * ({real_literal(sigma)} - {value}))))"


def round_source(links, beta: float, sequential: bool, transfer: tuple[float, float] | None) -> list[str]:
    """The body of ``ebn_round(P, a, e, GT, F, X) -> (per-goal list, activation list,
    executability × activation list)``.

    ``P``: the previous per-goal activations, flat (behavior-major); ``a``: the previous
    activations; ``e``: the executabilities; ``GT``: the goal-link terms, flat, 0.0 where
    there is none; ``F``, ``X``: per link entry its factor gain · (1 − τ) or gain · τ, and
    its expectation.
    """
    B, G = links.plan.n_behaviors, links.n_goals
    has_goal_term = set(zip(links.goal_target.tolist(), links.goal_goal.tolist()))
    lines: list[str] = []
    if transfer is not None and not sequential:
        lines.append("S = [" + _transfer_code("x", *transfer) + " for x in P]")

    def spread_from(holder: int, g: int, k: int) -> str:
        if sequential and holder < k:        # already updated this round
            local = f"n{holder}_{g}"
            return _transfer_code(local, *transfer) if transfer is not None else local
        if transfer is not None:
            return f"S[{holder * G + g}]" if not sequential else _transfer_code(f"P[{holder * G + g}]", *transfer)
        return f"P[{holder * G + g}]"

    for k in range(B):
        for g in range(G):
            best = f"n{k}_{g}"          # the value so far, and m its magnitude
            if (k, g) in has_goal_term:
                lines.append(f"{best} = GT[{k * G + g}] or 0.0")
                lines.append(f"m = {best} if {best} >= 0.0 else -{best}")
            else:
                lines.append(f"{best} = 0.0")
                lines.append("m = 0.0")
            for entry in links.rows_of[k]:
                source = int(links.link_source[entry])
                lines.append(f"v = F[{entry}] * {spread_from(source, g, k)} * X[{entry}]")
                lines.append(f"w = v if v >= 0.0 else -v")
                lines.append(f"if w > m: {best} = v; m = w")
    cells = ", ".join(f"n{k}_{g}" for k in range(B) for g in range(G))
    for k in range(B):
        total = "0.0"
        for g in range(G):
            total = f"({total} + n{k}_{g})"
        lines.append(f"a{k} = a[{k}] * {real_literal(beta)} + {total}")
    activations = ", ".join(f"a{k}" for k in range(B))
    values = ", ".join(f"e[{k}] * a{k}" for k in range(B))
    lines.append(f"return [{cells}], [{activations}], [{values}]")
    return lines


def prepare_source(links) -> list[str]:
    """The body of ``ebn_prepare(T, W) -> (e, GT, F, X)``: from the truths ``T`` and the
    goals' strengths ``W``, each behavior's executability and the per-tick terms the round
    reads (`round_source`), each product in the numpy engine's order."""
    B, G = links.plan.n_behaviors, links.n_goals

    def ex(prob: float, degree: int) -> str:
        return f"({real_literal(prob)} * T[{degree}])" if degree >= 0 else real_literal(prob)

    executability = []
    for k in range(B):
        product = "1.0"
        for column, p in enumerate(links.plan.pre[k]):
            truth = f"(1.0 - T[{p}])" if links.pre_negated[k, column] else f"T[{p}]"
            product = f"({product} * {truth})"
        executability.append(product)
    cells = ["0.0"] * (B * G)
    for target, goal, gain, prob, degree in zip(links.goal_target.tolist(), links.goal_goal.tolist(),
                                                links.goal_gain.tolist(), links.goal_prob.tolist(),
                                                links.goal_degree.tolist()):
        cells[target * G + goal] = f"({real_literal(gain)} * W[{goal}]) * {ex(prob, degree)}"
    factors, expectations = [], []
    for entry in range(links.n_links):
        p = int(links.link_sensor[entry])
        truth = f"(1.0 - T[{p}])" if links.link_negated[entry] else f"T[{p}]"
        truth = f"(1.0 - {truth})" if links.link_successor[entry] else truth
        factors.append(f"{real_literal(float(links.link_gain[entry]))} * {truth}")
        expectations.append(ex(float(links.link_prob[entry]), int(links.link_degree[entry])))
    return [f"return [{', '.join(executability)}], [{', '.join(cells)}], [{', '.join(factors)}], "
            f"[{', '.join(expectations)}]"]


def compile_round(links, beta: float, sequential: bool, transfer: tuple[float, float] | None,
                  name: str) -> tuple[Callable, Callable]:
    """The written-out per-tick terms (`prepare_source`) and round (`round_source`) of
    ``links``, compiled."""
    from bndsl.runtime.expressions import compile_function

    prepare = compile_function("ebn_prepare", "T, W", prepare_source(links), f"<{name} ebn terms>")
    function = compile_function("ebn_round", "P, a, e, GT, F, X", round_source(links, beta, sequential, transfer),
                                f"<{name} ebn round>")
    function.__globals__["_exp"] = math.exp
    return prepare, function
