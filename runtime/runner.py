"""The run loop behind `bnc run`: a network, a world, and optionally the planner.

Each tick (DESIGN.md section 3): observe the world; stop when every goal is achieved
(or after the `--until` behavior ran, or at `max_ticks`, or when the world says so);
spread activation; select (the network's own winner, or with planning the plan's next
behavior, which runs in place of the winner and is reset as if selected); act.

With planning (`PlanExecutor`) a tree is built from the current network and world state
whenever there is no plan to follow: with ``execute = first`` after every plan step, with
``execute = sequence`` when the whole path has run, and in both modes at once when the
next planned behavior is not executable in the real state (a *replan*).  A plan step
lasts the model's ``ticks_per_step`` real ticks (1 for symbolic models).  The root of each tree is this very tick's
state and observation, so the real tick is reused as the root's tick.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable

from bndsl import ir
from bndsl.runtime.interpreter import Interpreter, Spread, State, TickResult
from bndsl.runtime.planner import Planner, SearchTree, goal_activations
from bndsl.runtime.forward_model import ForwardModel
from bndsl.runtime.worlds import World

STOP_GOALS = "goals"
STOP_UNTIL = "until"
STOP_MAX_TICKS = "max_ticks"
STOP_STUCK = "stuck"


@dataclass
class PlanningStats:
    """What planning cost over one run: trees built, their nodes, time per decision."""

    decisions: int = 0
    replans: int = 0
    """Plans abandoned because their next behavior was not executable in the real state."""
    nodes: int = 0
    expanded: int = 0
    transposition_hits: int = 0
    seconds: list[float] = field(default_factory=list)

    def as_json(self) -> dict[str, Any]:
        ms = [s * 1000.0 for s in self.seconds]
        return {
            "decisions": self.decisions,
            "replans": self.replans,
            "nodes": self.nodes,
            "expanded": self.expanded,
            "transposition_hits": self.transposition_hits,
            "nodes_per_decision": round(self.nodes / self.decisions, 3) if self.decisions else 0,
            "ms_per_decision": round(sum(ms) / len(ms), 3) if ms else 0.0,
            "ms_max": round(max(ms), 3) if ms else 0.0,
        }


class PlanExecutor:
    """Chooses the behavior of each real tick from behavior search trees."""

    def __init__(self, planner: Planner, on_tree: Callable[[SearchTree], None] | None = None):
        self.planner = planner
        self.queue: list[int] = []
        self.stats = PlanningStats()
        self.on_tree = on_tree

    def choose(self, state: State, tick: Spread, model: Callable[[], ForwardModel]) -> int | None:
        """The behavior to run this tick, given the real tick (spread on ``state``) and a
        function giving a forward model whose initial state is the world's now (called
        only when a tree is built)."""
        if self.queue and not tick.executable[self.queue[0]]:
            self.stats.replans += 1
            self.queue = []
        if not self.queue:
            model = self.planner.model = model()
            tree = self.planner.build(state, root_tick=tick)
            self.stats.decisions += 1
            self.stats.nodes += tree.nodes
            self.stats.expanded += tree.expanded
            self.stats.transposition_hits += tree.transposition_hits
            self.stats.seconds.append(tree.seconds)
            if self.on_tree is not None:
                self.on_tree(tree)
            steps = tree.sequence[:1] if self.planner.plan_settings.execute == "first" else tree.sequence
            hold = max(1, int(getattr(model, "ticks_per_step", 1)))
            self.queue = [behavior for behavior in steps for _ in range(hold)]
            if self.queue and not tick.executable[self.queue[0]]:
                self.queue = []          # the model disagrees with the real world at the root
        if not self.queue:
            return tick.winner
        return self.queue.pop(0)


@dataclass
class RunRecord:
    """The outcome of one run, as `bnc run --json` reports it (DESIGN.md section 4)."""

    ticks: int = 0
    selections: int = 0
    sequence: list[str] = field(default_factory=list)
    goals: dict[str, float] = field(default_factory=dict)
    achieved: bool = False
    stop: str = ""
    planning: PlanningStats | None = None


def run(
    network: ir.Network,
    world: World,
    *,
    interpreter: Interpreter | None = None,
    plan: ir.Plan | None = None,
    planning: bool = False,
    seed: int = 0,
    max_ticks: int = 1000,
    until: int | None = None,
    on_tick: Callable[[TickResult], None] | None = None,
    on_tree: Callable[[SearchTree], None] | None = None,
) -> RunRecord:
    """Run ``network`` in ``world`` and say how it went.

    ``on_tick`` sees every committed tick (traces, progress bars); ``on_tree`` every
    behavior search tree.  ``plan`` overrides the program's `plan` block (its defaults
    when it has none).
    """
    interpreter = interpreter or Interpreter(network)
    world.reset(seed)
    state = interpreter.initial_state()
    record = RunRecord()
    executor = None
    if planning:
        planner = Planner(interpreter, world.forward_model(), plan or network.plan or ir.Plan())
        executor = PlanExecutor(planner, on_tree)
        record.planning = executor.stats
    goals: tuple[float, ...] = ()
    while True:
        observation = world.observe()
        goals = goal_activations(interpreter, observation, state.counts)
        if until is None and goals and not any(goals):
            record.stop, record.achieved = STOP_GOALS, True
            break
        reason = world.stop_reason()
        if reason is not None:
            record.stop = reason
            break
        if record.ticks >= max_ticks:
            record.stop = STOP_MAX_TICKS
            break
        spread = interpreter.spread(state, observation.inputs, observation.counts or None)
        if world.static and not spread.executable.any():
            record.stop = STOP_STUCK
            break
        if executor is None:
            selected = spread.winner
        else:
            selected = executor.choose(state, spread, world.forward_model)
        result = interpreter.commit(state, spread, selected)
        if on_tick is not None:
            on_tick(result)
        world.act(result.outputs, selected)
        record.ticks += 1
        if selected is not None:
            record.selections += 1
            record.sequence.append(network.behaviors[selected].name)
            if selected == until:
                record.stop, record.achieved = STOP_UNTIL, True
                break
    if record.stop != STOP_GOALS:
        goals = goal_activations(interpreter, world.observe(), state.counts)
    record.goals = {g.name: float(v) for g, v in zip(network.goals, goals)}
    return record

