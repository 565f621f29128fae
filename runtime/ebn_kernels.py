"""Generated Python for one ebn round of a small network (the `compiled` engine of rule ebn).

The per-goal absmax of spec/semantics.md section 14 written out for one network: one
local per behavior and goal, every link entry a multiplication and a comparison, in the
order the numpy engine (`bndsl.runtime.ebn_absmax.absmax`) and the scalar reference
use, so all give the same bits.  Small networks spend their time in numpy's per-call
overhead, not in arithmetic; the written-out round avoids it, as `runtime.kernels` does
for the threshold loop.  The per-tick terms come in as lists and are unpacked into
locals once per round; a multiplication by the literal 1.0 is left out (it is exact).
"""

from __future__ import annotations

import math
from typing import Callable

from bndsl.runtime.expressions import real_literal


def _transfer_code(value: str, gain: float, sigma: float) -> str:
    return f"(1.0 / (1.0 + _exp({real_literal(gain)} * ({real_literal(sigma)} - {value}))))"


def _times(product: str, factor: str) -> str:
    """``product * factor``, or ``product`` when the factor is the literal 1.0."""
    return product if factor == "1.0" else f"{product} * {factor}"


def _names(prefix: str, count: int) -> str:
    """``prefix0, prefix1, ...,`` (a trailing comma, so one name unpacks too)."""
    return "".join(f"{prefix}{i}, " for i in range(count))


def round_source(links, beta: float, sequential: bool, transfer: tuple[float, float] | None) -> list[str]:
    """The body of ``ebn_round(P, a, e, GT, F, X) -> (per-goal list, activation list,
    executability × activation list)``.

    ``P``: the previous per-goal activations, flat (behavior-major); ``a``: the previous
    activations; ``e``: the executabilities; ``GT``: the goal-link terms, flat, 0.0 where
    there is none; ``F``, ``X``: per link entry its factor gain · (1 − τ) or gain · τ, and
    its expectation (`prepare_source`).
    """
    B, G = links.plan.n_behaviors, links.n_goals
    has_goal_term = set(zip(links.goal_target.tolist(), links.goal_goal.tolist()))
    unit_expectation = [_expectation_code(links, entry) == "1.0" for entry in range(links.n_links)]
    lines: list[str] = []
    if B * G:
        lines.append(f"{_names('p', B * G)}= P")
        if transfer is not None and not sequential:
            lines += [f"s{i} = {_transfer_code(f'p{i}', *transfer)}" for i in range(B * G)]
    if links.n_links:
        lines.append(f"{_names('f', links.n_links)}= F")
        if not all(unit_expectation):
            lines.append(f"{_names('x', links.n_links)}= X")

    def spread_from(holder: int, g: int, k: int) -> str:
        if sequential and holder < k:        # already updated this round
            local = f"n{holder}_{g}"
            return _transfer_code(local, *transfer) if transfer is not None else local
        if transfer is not None:
            return f"s{holder * G + g}" if not sequential else _transfer_code(f"p{holder * G + g}", *transfer)
        return f"p{holder * G + g}"

    for k in range(B):
        entries = links.rows_of[k]
        for g in range(G):
            best = f"n{k}_{g}"          # the value so far, and m its magnitude
            if (k, g) in has_goal_term:
                lines.append(f"{best} = GT[{k * G + g}] or 0.0")
                if entries:
                    lines.append(f"m = {best} if {best} >= 0.0 else -{best}")
            else:
                lines.append(f"{best} = 0.0")
                if entries:
                    lines.append("m = 0.0")
            for position, entry in enumerate(entries):
                source = int(links.link_source[entry])
                value = f"f{entry} * {spread_from(source, g, k)}"
                lines.append(f"v = {value}" if unit_expectation[entry] else f"v = {value} * x{entry}")
                lines.append("w = v if v >= 0.0 else -v")
                lines.append(f"if w > m: {best} = v" + ("; m = w" if position + 1 < len(entries) else ""))
    cells = ", ".join(f"n{k}_{g}" for k in range(B) for g in range(G))
    if B:
        lines.append(f"{_names('a', B)}= a")
    for k in range(B):
        total = "0.0"
        for g in range(G):
            total = f"({total} + n{k}_{g})"
        lines.append(f"a{k} = a{k} * {real_literal(beta)} + {total}")
    activations = ", ".join(f"a{k}" for k in range(B))
    values = ", ".join(f"e[{k}] * a{k}" for k in range(B))
    lines.append(f"return [{cells}], [{activations}], [{values}]")
    return lines


def _expectation_code(links, entry: int) -> str:
    return _ex_code(float(links.link_prob[entry]), int(links.link_degree[entry]))


def _ex_code(prob: float, degree: int) -> str:
    """An effect's expectation p · τ(degree), or the literal p without a degree."""
    return f"({real_literal(prob)} * T[{degree}])" if degree >= 0 else real_literal(prob)


def prepare_source(links) -> list[str]:
    """The body of ``ebn_prepare(T, W) -> (e, GT, F, X)``: from the truths ``T`` and the
    goals' strengths ``W``, each behavior's executability and the per-tick terms the round
    reads (`round_source`), each product in the numpy engine's order."""
    B, G = links.plan.n_behaviors, links.n_goals
    executability = []
    for k in range(B):
        product = "1.0"
        for column, p in enumerate(links.plan.pre[k]):
            truth = f"(1.0 - T[{p}])" if links.pre_negated[k, column] else f"T[{p}]"
            product = truth if product == "1.0" else f"({product} * {truth})"     # 1.0 · x is x
        executability.append(product)
    cells = ["0.0"] * (B * G)
    for target, goal, gain, prob, degree in zip(links.goal_target.tolist(), links.goal_goal.tolist(),
                                                links.goal_gain.tolist(), links.goal_prob.tolist(),
                                                links.goal_degree.tolist()):
        cells[target * G + goal] = _times(f"({real_literal(gain)} * W[{goal}])", _ex_code(prob, degree))
    factors, expectations = [], []
    for entry in range(links.n_links):
        p = int(links.link_sensor[entry])
        truth = f"(1.0 - T[{p}])" if links.link_negated[entry] else f"T[{p}]"
        truth = f"(1.0 - {truth})" if links.link_successor[entry] else truth
        factors.append(f"{real_literal(float(links.link_gain[entry]))} * {truth}")
        expectations.append(_expectation_code(links, entry))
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
