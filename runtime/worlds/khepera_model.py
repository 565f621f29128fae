"""The *world* forward model of the Khepera world, for the behavior search tree.

A model state is a `ModelState`: the simulator `Snapshot` of a predicted world plus the
inputs the robot would read there.  `predict` restores the parent's snapshot into the
model's own simulator, runs the behavior's `do` block for `ticks_per_step` ticks (reading
fresh inputs every tick, as the real run does), and captures the child.  States are
immutable values, so siblings start from the same parent, and the planner never learns
which world it runs against.

Why several ticks per plan step: one tick moves the robot at most 2.5 mm, so a depth-8 tree
of one-tick steps sees 20 mm ahead, where the light score hardly differs between behaviors
and planning is no better than chance (measured, spec/khepera.md).  With K ticks per step
the tree sees 8K ticks ahead; the run loop then holds each planned behavior for K ticks.

Why a separate, noise-free simulator: planning must never disturb the real world (the
real run continues exactly as if nobody had planned), and a model that added sensor noise
would rank leaves by the noise of a few light readings rather than by where the robot
goes.  The model's simulator is the real world's noise-free twin (same layout, battery and
physics), loaded from the real world's state at every decision.  Every `restore` is exact
(see `runtime.worlds.khepera`), so a prediction is a pure function of its parent state.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Hashable

from bndsl.runtime.forward_model import Controller, ForwardModel, Observation
from bndsl.runtime.worlds.khepera import KheperaWorld, Snapshot


@dataclass(frozen=True)
class ModelState:
    """A predicted world: its simulator snapshot and the inputs read there."""

    snapshot: Snapshot
    inputs: dict

    def __hash__(self) -> int:          # the inputs follow from the snapshot
        return hash(self.snapshot)


class KheperaModel(ForwardModel):
    """Predicts the Khepera world one tick per plan step (see the module docstring).

    ``simulator`` is the noise-free twin to roll in, ``start`` the real world's state at
    the decision, ``counts`` the network's proposition counts (constant: every sensor of
    a Khepera program is computed from the inputs)."""

    predicts_inputs = True
    trusted_inputs = True
    """The readings come from our own simulator with the types of `khepera_host.INPUT_TYPES`,
    and `khepera_host.check_interface` checked the program's declarations against them."""

    def __init__(self, simulator: KheperaWorld, start: Snapshot, counts: tuple[int, ...],
                 ticks_per_step: int = 1, input_names: tuple[str, ...] | None = None) -> None:
        if ticks_per_step < 1:
            raise ValueError("ticks_per_step must be at least 1")
        self.simulator = simulator
        self.input_names = input_names
        self.start = start
        self.counts = tuple(counts)
        self.ticks_per_step = int(ticks_per_step)
        self.ticks_simulated = 0

    def _inputs(self) -> dict:
        """The simulator's readings, restricted to the inputs the network declares (None:
        it declares them all)."""
        readings = self.simulator.observe()
        if self.input_names is None:
            return readings
        return {name: readings[name] for name in self.input_names}

    def _read(self) -> ModelState:
        return ModelState(self.simulator.capture(), self._inputs())

    def initial(self) -> ModelState:
        self.simulator.restore(self.start)
        return self._read()

    def predict(self, state: ModelState, behavior: int, controller: Controller) -> ModelState:
        simulator = self.simulator
        simulator.restore(state.snapshot)
        simulator.act(controller(state.inputs))
        for _ in range(self.ticks_per_step - 1):
            simulator.act(controller(self._inputs()))
        self.ticks_simulated += self.ticks_per_step
        return self._read()

    def observe(self, state: ModelState) -> Observation:
        return Observation(state.inputs, self.counts)

    def key(self, state: ModelState) -> Hashable:
        """The snapshot itself: the simulator is deterministic and every restore exact, so
        equal snapshots have equal futures."""
        return state.snapshot
