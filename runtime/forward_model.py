"""Forward models: what the planner asks a world to predict.

The behavior search tree (`runtime.planner`) needs, for every node,
the world as it would be after the node's behavior ran.  A *forward model* supplies that
prediction and nothing else; the planner never knows which world it runs against.

Two kinds exist:

- *symbolic* (`runtime.worlds.symbolic.SymbolicModel`): the world is the count of every
  state proposition; running a behavior applies its add list (+1) and delete list (-1).
  It predicts no inputs, so the planner scores leaves by goals and activation.
- *world* (the Khepera simulator, `runtime.worlds.khepera*`): the simulator state is
  saved, rolled forward while the behavior's `do` block drives it, and restored.  It
  predicts inputs, so the program's `score` expression can rank leaves.

The interface is *functional*: model states are immutable values owned by tree nodes,
and `predict` returns a new one without touching its argument.  That is what lets a
node keep "its" world state (Figure 2 of the paper) and lets siblings start from the
same parent state.  A simulator that mutates one space implements `predict` as
restore-parent, roll forward, save-child (`SaveRestoreModel` below does exactly that),
which costs one pose restore per node instead of one `Space.copy()`.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import Any, Callable, Hashable, Mapping

InputValue = float | bool | list[float] | list[bool]
"""A value of one declared input: scalar, or a list for an array input."""

Outputs = dict[str, float | bool]
"""Actuator values by output name, as a behavior's `do` block assigns them."""

Controller = Callable[[Mapping[str, InputValue]], Outputs]
"""A behavior's `do` block as a function of the inputs, built by the planner from the
interpreter.  A world model that rolls several simulator steps per behavior calls it once
per step with fresh inputs, exactly as the real run would."""


@dataclass(frozen=True)
class Observation:
    """What the network reads in one tick: the host's inputs and the proposition counts.

    ``inputs`` maps every declared input name to its value (may be empty for a purely
    symbolic network).  ``counts`` has one entry per sensor of the network, in
    declaration order (the layout of `ir.Network.init`); entries of computed sensors are
    ignored, a state proposition is true while its count is positive.
    """

    inputs: Mapping[str, InputValue] = field(default_factory=dict)
    counts: tuple[int, ...] = ()


class ForwardModel(ABC):
    """Predicts the world after a behavior runs, for the planner's tree nodes.

    States are opaque immutable values; the planner only stores them, passes them back,
    and (when `key` returns one) compares keys for its transposition table.
    """

    predicts_inputs: bool = False
    """True when `observe` returns predicted *inputs* (so the program's `score`
    expression can be evaluated on them); False when only the counts are predicted."""

    trusted_inputs: bool = False
    """True when `observe` (and the inputs `predict` hands its controller) map exactly
    the network's declared inputs to values of the declared types (float, bool, a list or
    tuple of floats of the declared length), produced by the model itself from an
    interface checked once: the planner then reads them with
    `Interpreter.trusted_values` instead of re-validating them at every node and
    simulated tick.  Leave False for anything that passes on outside data."""

    ticks_per_step: int = 1
    """How many world ticks one plan step lasts: `predict` rolls a behavior forward that
    long, and the run loop holds each planned behavior for as many real ticks (each still
    spreads; the behavior runs in place of the winner and is reset as if selected).  One
    tick of a Khepera robot moves it a few millimetres, so a tree of 8 one-tick steps sees
    too little; symbolic models keep 1 (a step is one selection)."""

    @abstractmethod
    def initial(self) -> Any:
        """The model state matching the real world now: the root of a new tree."""

    @abstractmethod
    def predict(self, state: Any, behavior: int, controller: Controller) -> Any:
        """The state after ``behavior`` (an index into `ir.Network.behaviors`) runs from
        ``state`` for one plan step.  Must not modify ``state``.  ``controller`` gives
        the behavior's outputs for given inputs."""

    @abstractmethod
    def observe(self, state: Any) -> Observation:
        """The observation the network would read in ``state``."""

    def predict_running(self, state: Any, running: tuple[int, ...], controller: Controller) -> Any:
        """The state after the behaviors of ``running`` (rule ebn: the tick's running set,
        in grant order) run together for one plan step.  ``controller`` gives the outputs
        of all of them (the defaults, then each `do` block in grant order, as the real tick
        makes them), so a model that rolls a simulator by the outputs predicts the set with
        `predict`; a model that applies effects instead (the symbolic one) overrides this."""
        return self.predict(state, running[0], controller)

    def key(self, state: Any) -> Hashable | None:
        """A hashable summary such that equal keys mean equal predictions from here on,
        or None when the model cannot promise that (disables transpositions)."""
        return None


class SaveRestoreModel(ForwardModel):
    """Adapter for a simulator that mutates one live state: implement `save`, `restore`,
    `roll` and `read`, and the functional interface follows.

    `predict` restores the parent, rolls forward, saves the child, and finally restores
    whatever was live before, so the real world is left exactly as the planner found it.
    """

    @abstractmethod
    def save(self) -> Any:
        """An immutable snapshot of the live simulator state."""

    @abstractmethod
    def restore(self, snapshot: Any) -> None:
        """Make ``snapshot`` the live simulator state."""

    @abstractmethod
    def roll(self, behavior: int, controller: Controller) -> None:
        """Advance the live state while ``behavior`` runs for one plan step."""

    @abstractmethod
    def read(self) -> Observation:
        """The observation of the live state."""

    def initial(self) -> Any:
        return self.save()

    def predict(self, state: Any, behavior: int, controller: Controller) -> Any:
        live = self.save()
        try:
            self.restore(state)
            self.roll(behavior, controller)
            return self.save()
        finally:
            self.restore(live)

    def observe(self, state: Any) -> Observation:
        live = self.save()
        try:
            self.restore(state)
            return self.read()
        finally:
            self.restore(live)
