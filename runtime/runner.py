"""The run loop behind `bnc run`: a network, a world, and optionally the planner.

Each tick: observe the world; stop when every goal is achieved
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
from bndsl.runtime.livelock import STOP_STUCK, LivelockDetector, Stuck
from bndsl.runtime.planner import Planner, SearchTree, goal_activations
from bndsl.runtime.forward_model import ForwardModel
from bndsl.runtime.worlds import BoundWorld, WorldError, WorldFailure

STOP_GOALS = "goals"
STOP_UNTIL = "until"
STOP_MAX_TICKS = "max_ticks"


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
            try:
                tree = self.planner.build(state, root_tick=tick)
            finally:
                finish = getattr(model, "finish", None)
                if finish is not None:
                    finish()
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
    """The outcome of one run: what `bnc run --json`, a sweep's episode and an experiment's
    trial report (`as_json`)."""

    ticks: int = 0
    selections: int = 0
    sequence: list[str] = field(default_factory=list)
    goals: dict[str, float] = field(default_factory=dict)
    achieved: bool = False
    stop: str = ""
    planning: PlanningStats | None = None
    measures: dict[str, Any] = field(default_factory=dict)
    """The world's own per-episode figures (`measures()` hook, e.g. ``reward`` and
    ``env_steps`` of a Gymnasium run), reported beside the run's own."""
    world_summary: dict[str, Any] = field(default_factory=dict)
    stuck: Stuck | None = None
    """Where and with which behaviors the run livelocked, when ``stop`` is ``stuck`` for that
    reason (`runtime.livelock`)."""
    running: list[list[str]] | None = None
    """Under rule ebn, beside each entry of ``sequence`` the tick's whole running set in
    grant order (its first is that entry); None under the single-winner rules."""

    def as_json(self) -> dict[str, Any]:
        """``ticks``, ``selections``, ``sequence``, ``goals``, ``achieved``, ``stop``,
        ``running`` (rule ebn), the world's measures, ``stuck`` (when the run livelocked),
        ``planning`` (when planning) and ``world_summary``."""
        document: dict[str, Any] = {
            "ticks": self.ticks,
            "selections": self.selections,
            "sequence": list(self.sequence),
            "goals": dict(self.goals),
            "achieved": self.achieved,
            "stop": self.stop,
            **({"running": [list(names) for names in self.running]} if self.running is not None else {}),
            **self.measures,
        }
        if self.stuck is not None:
            document["stuck"] = self.stuck.as_json()
        if self.planning is not None:
            document["planning"] = self.planning.as_json()
        document["world_summary"] = self.world_summary
        return document


def run(
    network: ir.Network,
    world,
    *,
    interpreter: Interpreter | None = None,
    plan: ir.Plan | None = None,
    planning: bool = False,
    seed: int = 0,
    max_ticks: int = 1000,
    until: int | None = None,
    on_tick: Callable[[TickResult], None] | None = None,
    on_tree: Callable[[SearchTree], None] | None = None,
    detect_livelock: bool = True,
) -> RunRecord:
    """Run ``network`` in ``world`` and say how it went.

    ``on_tick`` sees every committed tick (traces, progress bars); ``on_tree`` every
    behavior search tree.  ``plan`` overrides the program's `plan` block (its defaults
    when it has none).  ``world`` is a `BoundWorld` or any object of the world protocol.
    An exception inside the world is raised again as `WorldFailure`.  With
    ``detect_livelock`` a world that reports its ``position()`` ends the run as ``stuck``
    when it goes round in circles (`runtime.livelock`).
    """
    interpreter = interpreter or Interpreter(network)
    if not isinstance(world, BoundWorld):
        world = BoundWorld(world, network, type(world).__name__)
    record = RunRecord()
    _loop(network, world, interpreter, record, plan, planning, seed, max_ticks, until, on_tick, on_tree,
          detect_livelock)
    return record


def _world_failure(world: BoundWorld, call: str, record: RunRecord, exc: Exception) -> Exception:
    """The exception to raise for ``exc`` escaping ``call``: a `WorldFailure`, since the
    world's own forward model (Khepera's) is called by the planner, not through
    `BoundWorld`; a `WorldError` (already a one-line message) or `WorldFailure` as it is."""
    if isinstance(exc, (WorldError, WorldFailure)):
        return exc
    failure = WorldFailure(world.name, call, record.ticks, exc)
    failure.__cause__ = exc
    return failure


def _loop(network, world, interpreter, record, plan, planning, seed, max_ticks, until, on_tick, on_tree,
          detect_livelock) -> None:
    world.reset(seed)
    state = interpreter.initial_state()
    executor = None
    if planning:
        try:
            model = world.forward_model()
        except Exception as exc:
            raise _world_failure(world, "save", record, exc)
        planner = Planner(interpreter, model, plan or network.plan or ir.Plan())
        executor = PlanExecutor(planner, on_tree)
        record.planning = executor.stats
    livelock = LivelockDetector([b.name for b in network.behaviors]) \
        if detect_livelock and world.reports_position else None
    # every tick's calls, looked up once
    observe, stop_reason, act, spread_of, commit = (world.observe, world.stop_reason, world.act,
                                                     interpreter.spread, interpreter.commit)
    names, sequence, static = [b.name for b in network.behaviors], record.sequence, world.static
    if interpreter.ebn is not None:
        record.running = []
    running_sets = record.running
    goals = ()
    while True:
        world.tick = record.ticks
        observation = observe()
        # The tick's spread evaluates the goals from this observation as `goal_activations`
        # would (the same inputs and counts): a run that stops here only discards it.
        spread = spread_of(state, observation.inputs, observation.counts or None)
        goals = spread.goals
        if until is None and len(goals) and not goals.any():
            record.stop, record.achieved = STOP_GOALS, True
            break
        reason = stop_reason()
        if reason is not None:
            record.stop = reason
            break
        if record.ticks >= max_ticks:
            record.stop = STOP_MAX_TICKS
            break
        if static and not spread.executable.any():
            record.stop = STOP_STUCK
            break
        if executor is None:
            selected = spread.winner
        else:
            try:                             # a try costs nothing until something raises
                selected = executor.choose(state, spread, world.forward_model)
            except Exception as exc:
                raise _world_failure(world, "predict", record, exc)
        result = commit(state, spread, selected)
        if on_tick is not None:
            on_tick(result)
        act(result.outputs, selected, getattr(result, "running", None))
        record.ticks += 1
        if selected is not None:
            record.selections += 1
            sequence.append(names[selected])
            if running_sets is not None:
                running_sets.append([names[b] for b in result.running])
            if selected == until or until in getattr(result, "running", ()):   # ebn runs several
                record.stop, record.achieved = STOP_UNTIL, True
                break
        if livelock is not None:
            world.tick = record.ticks
            record.stuck = livelock.update(selected, world.position())
            if record.stuck is not None:
                record.stop = STOP_STUCK
                break
    if record.stop != STOP_GOALS:
        goals = goal_activations(interpreter, world.observe(), state.counts)
    record.goals = {g.name: float(v) for g, v in zip(network.goals, goals)}
    record.measures = world.measures()
    record.world_summary = world.summary()

