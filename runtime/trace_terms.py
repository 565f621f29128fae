"""Why a behavior got its activation: a tick's Δ1, Δ2 and Δ3 by source, for the inspector.

The interpreter's hot path computes only sums (`runtime.kernels`).  This module recomputes
one tick from the state before it, the tick's sensor truths and goal activations, round
by round with the plain numpy rules (`Topology.links`, `spreading.internal`'s edge lists,
`kernels.spread_round`), and splits every term by where it comes from:

- Δ1, per true precondition (sensor -> amount);
- Δ2, per goal the behavior adds (gain) or deletes (loss, negative);
- Δ3, per link into the behavior (source behavior and link type -> amount), summed over
  the tick's rounds and for the first round alone, since activation changes from round
  to round while the links do not;

with θ and the behavior's activation after every round of the threshold loop.  It runs
only when a trace asks for it (`bnc run --trace F --terms`), so it costs nothing
otherwise; the rounds it replays end on the same activation vector as the tick did (the
numpy loop and the generated kernels agree to the bit, `runtime.kernels`), which the
tests check.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from bndsl.runtime import kernels
from bndsl.runtime.interpreter import Interpreter, State

MAX_EXPLAINED = 64
"""Above this many behaviors only the selected one is explained (a record per behavior
would outweigh the rest of the trace)."""


def tick_terms(interpreter: Interpreter, before: State, truths: np.ndarray, goals: np.ndarray,
               rounds: int, selected: int | None) -> dict[str, Any]:
    """The ``terms`` of a tick record; ``before`` is the state the tick started from."""
    topology = interpreter.topology
    params = interpreter.params
    names = interpreter.behavior_names
    B = len(names)
    links = topology.links(np.asarray(truths, dtype=bool))
    goal_drive = topology.goal_drive(np.asarray(goals, dtype=np.float64))
    drive = links.state_drive + goal_drive
    explained = list(range(B)) if B <= MAX_EXPLAINED else ([] if selected is None else [selected])
    cap = float(params.pi) * B
    kinds = _edge_kinds(topology)

    per_round_theta: list[float] = []
    per_round_activation: list[list[float]] = []
    first: dict[int, dict[tuple[str, str], float]] = {b: {} for b in explained}
    total: dict[int, dict[tuple[str, str], float]] = {b: {} for b in explained}
    activation = before.activation.copy()
    theta = float(before.theta)
    wanted = np.zeros(B, dtype=bool)
    wanted[explained] = True
    for round_number in range(rounds):
        into = wanted[links.target] & (links.weight != 0.0)
        for edge in np.flatnonzero(into).tolist():
            key = (names[int(links.source[edge])], kinds[edge])
            amount = float(links.weight[edge] * activation[links.source[edge]])
            target = int(links.target[edge])
            total[target][key] = total[target].get(key, 0.0) + amount
            if round_number == 0:
                first[target][key] = first[target].get(key, 0.0) + amount
        for giver, taken in _inhibition(links, activation):
            holder = int(links.inhibited[giver])
            if wanted[holder] and taken:
                key = (names[int(links.inhibitor[giver])], "conflictor")
                total[holder][key] = total[holder].get(key, 0.0) - taken
                if round_number == 0:
                    first[holder][key] = first[holder].get(key, 0.0) - taken
        activation = kernels.spread_round(topology, links, activation, drive, cap)
        per_round_theta.append(theta)
        per_round_activation.append([float(activation[b]) for b in explained])
        theta *= float(params.theta_decay)

    behaviors = {}
    for column, b in enumerate(explained):
        behaviors[names[b]] = {
            "start": float(before.activation[b]),
            "delta1": _delta1(interpreter, links, truths, b),
            "delta2": _delta2(interpreter, goals, b),
            "delta3": [{"from": source, "type": kind, "first_round": first[b].get((source, kind), 0.0),
                        "all_rounds": amount}
                       for (source, kind), amount in total[b].items()],
            "after_rounds": [row[column] for row in per_round_activation],
        }
    return {"theta_rounds": per_round_theta, "final": activation.tolist(), "behaviors": behaviors}


def _edge_kinds(topology) -> list[str]:
    """The link type of every linear edge, in `Topology`'s edge order: predecessor links
    (holder -> adder), successor links (adder -> holder), then linear conflictors."""
    kinds = ["predecessor"] * topology.n_enabling + ["successor"] * topology.n_enabling
    if topology.linear_conflicts:
        kinds += ["conflictor"] * topology.n_conflicting
    return kinds


def _inhibition(links, activation: np.ndarray) -> list[tuple[int, float]]:
    """maes89's conflictor takings this round, as `spreading.Topology.internal` computes them."""
    if not len(links.inhibitor):
        return []
    giver = activation[links.inhibitor]
    holder = activation[links.inhibited]
    taken = np.minimum(giver * links.inhibit_weight, holder)
    tolerance = kernels.TIE_TOLERANCE
    taken[links.inhibit_mutual & (giver < holder - tolerance * holder)] = 0.0
    return list(enumerate(taken.tolist()))


def _delta1(interpreter: Interpreter, links, truths: np.ndarray, behavior: int) -> dict[str, float]:
    topology = interpreter.topology
    sensors = interpreter.sensor_names
    result: dict[str, float] = {}
    for entry in np.flatnonzero(topology.precondition_behavior == behavior).tolist():
        sensor = int(topology.precondition_sensor[entry])
        if truths[sensor]:
            weight = float(topology.phi) if topology.spec.sensor_drive == "count" \
                else float(topology.precondition_weight[entry])
            result[sensors[sensor]] = result.get(sensors[sensor], 0.0) + weight
    return result


def _delta2(interpreter: Interpreter, goals: np.ndarray, behavior: int) -> dict[str, float]:
    topology = interpreter.topology
    names = interpreter.goal_names
    result: dict[str, float] = {}
    want = topology.wanted(goals)
    if topology.spec.goal_loss == "wanted":
        entries = [(int(g), float(w) * float(want[g]))
                   for b, g, w in zip(topology.goal_entry_behavior, topology.goal_entry_goal, topology.goal_entry_weight)
                   if b == behavior]
    else:
        entries = [(int(g), float(w) * float(want[g]))
                   for b, g, w in zip(topology.added_goal_behavior, topology.added_goal, topology.added_goal_weight)
                   if b == behavior]
        entries += [(int(g), -float(w) * (1.0 - float(goals[g])))
                    for b, g, w in zip(topology.deleted_goal_behavior, topology.deleted_goal, topology.deleted_goal_weight)
                    if b == behavior]
    for g, amount in entries:
        result[names[g]] = result.get(names[g], 0.0) + amount
    return result
