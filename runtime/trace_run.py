"""The trace of a run in a world: header, tick records with the world's state, trees.

`RunTrace` plugs into the run loop's callbacks (`runner.run`'s ``on_tick`` and
``on_tree``) and writes to any `trace.TraceSink`; `bnc run --trace`, `bnc run --view` and
`bnc experiment`'s first trials (through `episodes.run_episode`'s watcher) all write their
records through it, and `close()` ends every trace.  A run's tick record is `bnc step`'s
plus, after those keys: ``true`` (the true sensors), ``goals`` (goal activations),
``world`` (the world's state the network observed, `trace_world`), with planning
``winner`` (the network's own choice, which the plan may override) and ``decision`` (the
tree record whose plan chose the behavior; under rule ebn a tree record names each node's
running set, `trace_tree`), and with ``terms`` the inspector's terms
(`trace_terms`, off by default: it replays every tick).
"""

from __future__ import annotations

from functools import partial
from typing import Any, Mapping

from bndsl import ir, rules
from bndsl.runtime.interpreter import Interpreter, TickResult
from bndsl.runtime.trace import TraceSink, header_record, trace_record
from bndsl.runtime.trace_world import world_scene, world_state


def run_settings(world: str, seed: int, plan: ir.Plan | None, max_ticks: int, until: str | None,
                 world_options: Mapping[str, str], **more: Any) -> dict[str, Any]:
    """The header's ``run``: how the run was made, the plan's settings when it planned,
    then the command's ``more`` (backend, rule; an experiment's trial and condition)."""
    run: dict[str, Any] = {"world": world, "seed": seed, "plan": plan is not None, "max_ticks": max_ticks,
                           "until": until, "world_options": dict(world_options)}
    if plan is not None:
        run.update(breadth=plan.breadth, depth=plan.depth, execute=plan.execute)
    return run | more


class RunTrace:
    """Builds a run's records and hands them to ``sink`` (see the module docstring)."""

    def __init__(self, sink: TraceSink, network: ir.Network, interpreter: Any, world: Any, world_name: str,
                 *, command: str = "run", run: Mapping[str, Any] | None = None, terms: bool = False,
                 plan: ir.Plan | None = None):
        """``terms``: replay every tick term by term (`runtime.trace_terms`), in the run's own
        precision; ValueError under rule ebn, whose ticks have no such terms."""
        if terms and rules.is_ebn(getattr(interpreter, "rule", None)):
            raise ValueError("rule `ebn` has no Δ1, Δ2 and Δ3 terms to trace")
        self.sink = sink
        self.network = network
        self.interpreter = interpreter
        self.world = world
        self.plan = plan
        self.decision: int | None = None
        self.sensor_names = tuple(s.name for s in network.sensors)
        self.goal_names = tuple(g.name for g in network.goals)
        self.explainer = Interpreter(network, getattr(interpreter, "rule", None),
                                     real=getattr(interpreter, "real", None)) if terms else None
        self.before = self.explainer.initial_state() if self.explainer is not None else None
        self._pending: dict | None = None
        self._header = (command, run, world_name)
        self.header: dict[str, Any] | None = None

    def _start(self) -> None:
        """Write the header once the run has begun (its first tree or tick, or its end):
        the scene is then the world as reset for this run (a MiniGrid layout depends on the
        seed), and the objects a scene lists where they start."""
        if self.header is None:
            command, run, world_name = self._header
            self.header = header_record(self.network, command, run, world_scene(self.world, world_name))
            self.sink.write(self.header)

    def on_tree(self, tree) -> None:
        from bndsl.runtime.planner import node_step
        from bndsl.runtime.trace_tree import tree_record

        self._start()
        self.decision = 0 if self.decision is None else self.decision + 1
        tick = tree.root.network_state.tick + 1
        step = partial(node_step, self.interpreter) if getattr(self.interpreter, "ebn", None) is not None else None
        self.sink.write(tree_record(tree, self.interpreter.behavior_names, self.decision, tick,
                                    self.plan or ir.Plan(), step))

    def _flush(self) -> None:
        """Write the tick held back for a world's own ``state()``, now that its action ran
        (a Gymnasium world's step reward belongs to the step)."""
        if self._pending is not None:
            try:
                state = self.world.state()
            except Exception:             # the run reports the world's failure; keep the line
                state = None
            if state is not None:
                self._pending["world"] = dict(state)
            self.sink.write(self._pending)
            self._pending = None

    def on_tick(self, result: TickResult) -> None:
        self._start()
        self._flush()
        record = trace_record(self.interpreter, result)
        truths = result.truths.tolist()
        record["true"] = [name for name, true in zip(self.sensor_names, truths) if true]
        record["goals"] = dict(zip(self.goal_names, (float(g) for g in result.goals.tolist())))
        own = callable(getattr(getattr(self.world, "world", self.world), "state", None))
        state = None if own else world_state(self.world)
        if state is not None:
            record["world"] = state
        if self.plan is not None:
            winner = result.winner
            record["winner"] = None if winner is None else self.interpreter.behavior_names[winner]
            record["decision"] = self.decision
        if self.explainer is not None:
            from bndsl.runtime.trace_terms import tick_terms

            record["terms"] = tick_terms(self.explainer, self.before, result.truths, result.goals,
                                         result.rounds, result.selected)
            self.before = self.explainer.successor(self.before, result, result.selected)
        if own:
            self._pending = record
        else:
            self.sink.write(record)

    def flush(self) -> None:
        self.sink.flush()

    def close(self) -> None:
        self._start()
        self._flush()
        self.sink.flush()
        close = getattr(self.sink, "close", None)
        if close is not None:
            close()
