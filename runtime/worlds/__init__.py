"""Worlds: what a network runs against, how a world is named, and the checks made at start.

`spec/worlds.md` is the protocol.  In short, a world is any object with

* ``inputs`` -- the input names it supplies and their types (``"real"``, ``"bool"``,
  ``"real[8]"`` or `ir.ValueType`), checked against the network's declarations before the
  first tick;
* ``reset(seed)``, ``observe()`` (a mapping of input values, or an `Observation` when the
  world also holds proposition counts) and ``act(outputs[, selected])``;
* optionally ``done()`` (why the world ends the run, or None), ``save()``/``restore()``
  (planning; the default deep-copies the world's attributes), ``forward_model()`` (a faster
  model of its own), ``summary()``, ``scene()``/``state()`` (a static description and the
  per-tick state, for viewers), ``draw(ax)`` and ``render()`` (pictures for plots).

A world is named on the command line as a built-in name (`BUILTIN`), a name registered by
an installed package in the ``bndsl.worlds`` entry-point group, ``package.module:Class``,
or ``gym:ENV_ID`` (`runtime.worlds.gym`).  The ``-W KEY=VALUE`` options are passed to the
constructor as keyword arguments (strings); a constructor with a ``network`` parameter also
receives the checked `ir.Network`.

Everything the run loop, the planner, sweeps and experiments touch goes through `BoundWorld`,
the one adapter that fills in the optional parts, so no command knows any world by name.
"""

from __future__ import annotations

import copy
import importlib
import inspect
import os
import sys
from typing import Any, Callable, Hashable, Mapping

from bndsl import ir
from bndsl.runtime.forward_model import Controller, ForwardModel, Observation, Outputs

BUILTIN: dict[str, str] = {
    "symbolic": "bndsl.runtime.worlds.symbolic:SymbolicWorld",
    "khepera": "bndsl.runtime.worlds.khepera_host:create",
}
ENTRY_POINT_GROUP = "bndsl.worlds"
GYM_PREFIX = "gym:"
GYM_WORLD = "bndsl.runtime.worlds.gym:GymWorld"
"""The adapter behind every ``gym:ENV_ID`` name (named, like the built-ins, by a string so
that the protocol's module imports no world)."""
WORLD_HELP = ("symbolic, khepera, gym:ENV_ID, package.module:Class, or a name a package registers "
              "in the bndsl.worlds entry points")
WORLDS = BUILTIN
"""The built-in names (kept for callers that list them)."""


class WorldError(ValueError):
    """A world cannot be found, built, or does not fit the network: one line for the user."""


class WorldFailure(Exception):
    """The world's own code raised; ``__cause__`` is its exception (its traceback for --debug)."""

    def __init__(self, world: str, call: str, tick: int, error: BaseException):
        super().__init__(f"world `{world}` failed in {call}() at tick {tick}: {type(error).__name__}: {error}")


class World:
    """Optional base class of a world: the protocol's defaults, written down once.

    Subclassing is not required (`BoundWorld` supplies the same defaults to any object);
    it documents the hooks and lets a world override only what it has."""

    inputs: Mapping[str, Any] = {}
    static: bool = False
    """True when nothing but the selected behavior changes the world (a symbolic world):
    a tick with nothing executable then repeats forever and the run loop stops there."""
    ticks_per_step: int = 1
    """Real ticks one plan step lasts in the default forward model."""
    default_until: str | None = None
    """The behavior whose first selection ends an episode of this world's task when the
    command line gives no ``--until`` (None: episodes end when every goal is achieved)."""

    def reset(self, seed: int) -> None:
        raise NotImplementedError

    def observe(self) -> Mapping[str, Any] | Observation:
        raise NotImplementedError

    def act(self, outputs: Outputs, selected: int | None = None) -> None:
        raise NotImplementedError

    def done(self) -> str | None:
        return None

    def summary(self) -> dict[str, Any]:
        return {}

    def measures(self) -> dict[str, Any]:
        return {}

    def position(self) -> tuple[float, float] | None:
        """Where the agent is (any planar unit), for the run loop's livelock check
        (`runtime.livelock`); None when the world has no such notion."""
        return None


def parse_type(text: Any) -> ir.ValueType:
    """``"real"``, ``"bool"``, ``"real[8]"`` (or a `ValueType`) as a `ValueType`."""
    if isinstance(text, ir.ValueType):
        return text
    spelled = str(text).replace(" ", "")
    base, bracket, rest = spelled.partition("[")
    if base not in (ir.REAL, ir.BOOL) or (bracket and not rest.endswith("]")):
        raise WorldError(f"`{text}` is not an input type (real, bool, real[N], bool[N])")
    if not bracket:
        return ir.ValueType(base)
    try:
        size = int(rest[:-1])
    except ValueError:
        raise WorldError(f"`{text}` is not an input type (real, bool, real[N], bool[N])") from None
    return ir.ValueType(base, size)


def input_location(network: ir.Network, name: str) -> str:
    """``FILE:LINE:COL`` of the declaration of input ``name`` (``FILE`` when unknown)."""
    try:
        from bndsl.parser import parse
        from bndsl import ast

        with open(network.source, encoding="utf-8") as handle:
            program, _ = parse(handle.read(), network.source)
        for item in program.items if program is not None else ():
            if isinstance(item, ast.InputDecl) and item.name.id == name:
                return f"{network.source}:{item.span.line}:{item.span.col}"
    except (OSError, UnicodeDecodeError, AttributeError):
        pass
    return network.source


def check_inputs(network: ir.Network, supplied: Mapping[str, Any], world: str) -> None:
    """`WorldError` (located at the network's declaration, listing what the world supplies)
    unless every input the network declares is supplied with the declared type."""
    types = {name: parse_type(kind) for name, kind in supplied.items()}
    listing = ", ".join(f"{name}: {kind}" for name, kind in types.items()) or "none"
    for declared in network.inputs:
        kind = types.get(declared.name)
        if kind is None:
            problem = f"input `{declared.name}` is not supplied by world `{world}`"
        elif kind != declared.type:
            problem = f"input `{declared.name}` is `{declared.type}` but world `{world}` supplies `{kind}`"
        else:
            continue
        raise WorldError(f"{input_location(network, declared.name)}: {problem} (its inputs: {listing})")


# --- naming and construction -------------------------------------------------------------


def _entry_point(name: str) -> str | None:
    from importlib.metadata import entry_points

    for entry in entry_points(group=ENTRY_POINT_GROUP):
        if entry.name == name:
            return entry.value
    return None


def import_module(module_name: str):
    """Import ``module_name`` from the Python path, or else from the current directory (as
    ``python -m`` would: the `bnc` script's own directory is what its path starts with)."""
    try:
        return importlib.import_module(module_name)
    except ModuleNotFoundError as exc:
        here = os.getcwd()
        if exc.name != module_name.partition(".")[0] or here in sys.path:
            raise
        sys.path.append(here)
        return importlib.import_module(module_name)


def resolve(name: str) -> tuple[Callable[..., Any], dict[str, str]]:
    """The factory (class or function) a world name stands for, and the options the name
    itself carries (``gym:ENV_ID`` carries ``env_id``)."""
    implied: dict[str, str] = {}
    if name.startswith(GYM_PREFIX):
        target, implied = GYM_WORLD, {"env_id": name[len(GYM_PREFIX):]}
    else:
        target = BUILTIN.get(name) or _entry_point(name)
    if target is None:
        if ":" not in name:
            raise WorldError(f"unknown world `{name}` (use {WORLD_HELP})")
        target = name
    module_name, _, attribute = target.partition(":")
    if not module_name or not attribute:
        raise WorldError(f"world `{name}`: expected package.module:Class (use {WORLD_HELP})")
    try:
        module = import_module(module_name)
    except (ImportError, ValueError, TypeError) as exc:    # a relative name such as `.x`
        raise WorldError(f"world `{name}`: cannot import `{module_name}` ({exc})") from None
    factory = getattr(module, attribute, None)
    if not callable(factory):
        raise WorldError(f"world `{name}`: `{module_name}` has no class or function `{attribute}`")
    return factory, implied


def world_module(name: str) -> str:
    """The module that defines world ``name`` (what a remote worker must be able to import)."""
    if name.startswith(GYM_PREFIX):
        return GYM_WORLD.partition(":")[0]
    target = BUILTIN.get(name) or _entry_point(name) or name
    return target.partition(":")[0]


def construct(factory: Callable[..., Any], name: str, network: ir.Network, options: dict[str, str]) -> Any:
    """``factory(**options)`` (plus ``network=`` when it takes one); an option it does not
    take, or a `ValueError`/`TypeError` it raises, is a one-line `WorldError`."""
    try:
        parameters = inspect.signature(factory).parameters
    except (TypeError, ValueError):
        parameters = {}
    open_keywords = any(p.kind is inspect.Parameter.VAR_KEYWORD for p in parameters.values())
    known = [p for p in parameters if p != "network" and parameters[p].kind in
             (inspect.Parameter.POSITIONAL_OR_KEYWORD, inspect.Parameter.KEYWORD_ONLY)]
    if not open_keywords:
        unknown = sorted(set(options) - set(known))
        if unknown:
            raise WorldError(f"world `{name}` has no option `{unknown[0]}` (options: {', '.join(known) or 'none'})")
    keywords = dict(options)
    if "network" in parameters:
        keywords["network"] = network
    try:
        return factory(**keywords)
    except (ValueError, TypeError) as exc:
        raise WorldError(f"world `{name}`: {exc}") from None


def create_world(name: str, network: ir.Network, options: Mapping[str, str] | None = None) -> "BoundWorld":
    """World ``name`` built with ``options`` and checked against ``network``; `WorldError`
    (a `ValueError`) with one line when it cannot be."""
    factory, implied = resolve(name)
    world = construct(factory, name, network, {**implied, **dict(options or {})})
    return BoundWorld(world, network, name)


# --- the adapter ---------------------------------------------------------------------------


def _act_arguments(method: Callable[..., Any]) -> int:
    """How many of ``(outputs, selected, running)`` a world's `act` takes: 1, 2 or 3."""
    try:
        parameters = list(inspect.signature(method).parameters.values())
    except (TypeError, ValueError):
        return 2
    if any(p.kind is inspect.Parameter.VAR_POSITIONAL for p in parameters):
        return 3
    return min(3, len([p for p in parameters if p.kind in (inspect.Parameter.POSITIONAL_ONLY,
                                                           inspect.Parameter.POSITIONAL_OR_KEYWORD)]))


class BoundWorld:
    """One world bound to one network: its interface checked, its observations made
    `Observation`s of exactly the declared inputs, its optional hooks given defaults.

    Attributes the protocol does not name are read through to the world itself (a
    Khepera run's ``history``, a Gymnasium run's ``env``)."""

    def __init__(self, world: Any, network: ir.Network, name: str):
        self.world = world
        self.network = network
        self.name = name
        for method in ("reset", "observe", "act"):
            if not callable(getattr(world, method, None)):
                raise WorldError(f"world `{name}` has no {method}() method (a world has inputs, reset, observe "
                                 "and act: spec/worlds.md)")
        supplied = getattr(world, "inputs", {}) or {}
        if not isinstance(supplied, Mapping):
            raise WorldError(f"world `{name}`: its `inputs` must map input names to types, not "
                             f"{type(supplied).__name__}")
        check_inputs(network, supplied, name)
        self._declared = tuple(i.name for i in network.inputs)
        self._declared_names = frozenset(self._declared)     # observe compares against it every tick
        self._counts = tuple(network.init)
        # the world's methods of every tick, looked up once
        self._observe, self._act = world.observe, world.act
        self._act_arguments = _act_arguments(world.act)
        self._done = getattr(world, "done", None)
        self._position = getattr(world, "position", None)
        self.static = bool(getattr(world, "static", False))
        self.ticks_per_step = max(1, int(getattr(world, "ticks_per_step", 1)))
        self.default_until = getattr(world, "default_until", None)
        self.tick = 0
        """The run's tick count, kept by the run loop for the messages of `WorldFailure`."""

    def _call(self, call: str, function: Callable[..., Any], *args: Any) -> Any:
        """``function(*args)``, an exception from the world's code becoming `WorldFailure`."""
        try:
            return function(*args)
        except (WorldError, WorldFailure):
            raise
        except Exception as exc:
            raise WorldFailure(self.name, call, self.tick, exc) from exc

    def _hook(self, call: str, *args: Any, default: Any = None) -> Any:
        """The world's optional hook ``call`` applied to ``args``, or ``default`` without one."""
        hook = getattr(self.world, call, None)
        return default if hook is None else self._call(call, hook, *args)

    def __getattr__(self, attribute: str) -> Any:
        if attribute == "world":           # not yet set: during unpickling
            raise AttributeError(attribute)
        return getattr(self.world, attribute)

    def reset(self, seed: int) -> None:
        self._call("reset", self.world.reset, seed)

    # The methods the run loop calls every tick catch the world's exceptions themselves
    # rather than through `_call`: one Python call per tick each, not two.

    def observe(self) -> Observation:
        try:
            raw = self._observe()
        except (WorldError, WorldFailure):
            raise
        except Exception as exc:
            raise WorldFailure(self.name, "observe", self.tick, exc) from exc
        if type(raw) is Observation:
            inputs, counts = raw.inputs, raw.counts
            if type(counts) is tuple and counts and inputs.keys() == self._declared_names:
                return raw                   # already what the network reads
            counts = counts or self._counts
        elif isinstance(raw, Observation):
            inputs, counts = raw.inputs, raw.counts or self._counts
        else:
            inputs, counts = raw, self._counts
        if not isinstance(inputs, Mapping):
            raise WorldError(f"world `{self.name}`: observe() gave {type(inputs).__name__}, not a mapping of "
                             "input names to values")
        if inputs.keys() != self._declared_names:
            missing = [name for name in self._declared if name not in inputs]
            if missing:
                raise WorldError(f"world `{self.name}`: observe() gave no value for `{missing[0]}`")
            inputs = {name: inputs[name] for name in self._declared}
        return Observation(inputs, tuple(counts))

    def act(self, outputs: Outputs, selected: int | None, running: tuple[int, ...] | None = None) -> None:
        """``running``: the behaviors that ran in the tick, in grant order (rule ebn);
        None is the selected behavior alone."""
        arguments = self._act_arguments
        try:
            if arguments == 2:
                self._act(outputs, selected)
            elif arguments >= 3:
                self._act(outputs, selected, (() if selected is None else (selected,)) if running is None else running)
            else:
                self._act(outputs)
        except (WorldError, WorldFailure):
            raise
        except Exception as exc:
            raise WorldFailure(self.name, "act", self.tick, exc) from exc

    def stop_reason(self) -> str | None:
        done = self._done
        if done is None:
            return None
        try:
            reason = done()
        except (WorldError, WorldFailure):
            raise
        except Exception as exc:
            raise WorldFailure(self.name, "done", self.tick, exc) from exc
        if reason is None or reason is False:
            return None
        return reason if isinstance(reason, str) else "done"

    @property
    def reports_position(self) -> bool:
        """Whether the world has a ``position()`` (the run loop's livelock check reads it)."""
        return callable(self._position)

    def position(self) -> tuple[float, float] | None:
        """Where the agent is, by the world's ``position()`` (None without one)."""
        position = self._position
        if position is None:
            return None
        try:
            return position()
        except (WorldError, WorldFailure):
            raise
        except Exception as exc:
            raise WorldFailure(self.name, "position", self.tick, exc) from exc

    def summary(self) -> dict[str, Any]:
        return dict(self._hook("summary", default={}))

    def measures(self) -> dict[str, Any]:
        """The world's per-episode figures that stand beside ticks and selections in every
        report (numbers or None; e.g. ``reward``, ``env_steps``)."""
        return dict(self._hook("measures", default={}))

    def scene(self) -> dict[str, Any] | None:
        """A static, JSON-ready description of the world (a viewer draws it once)."""
        return self._hook("scene")

    def state(self) -> dict[str, Any] | None:
        """The world's JSON-ready state now (a viewer draws it every tick)."""
        return self._hook("state")

    def optimum(self) -> dict[str, Any] | None:
        """``{"optimum": N, ...}``: the shortest solution from the start, in the unit the
        world measures (selections for a symbolic world, environment steps for a grid);
        None when the world cannot compute one."""
        return self._hook("optimum")

    def can_draw(self) -> bool:
        return callable(getattr(self.world, "draw", None))

    def render(self) -> Any:
        """An RGB picture (height x width x 3 array) of the world now, or None."""
        return self._hook("render")

    def draw(self, ax) -> None:
        """The world's drawing of itself and the run so far on matplotlib axes."""
        self._hook("draw", ax)

    def series(self) -> dict[str, list[float]]:
        return dict(self._hook("series", default={}))

    # planning

    def save(self) -> Any:
        """A snapshot of the live world: the world's own `save`, else a deep copy of its
        attributes; `WorldError` when neither works."""
        save = getattr(self.world, "save", None)
        if save is not None:
            return self._call("save", save)
        try:
            return copy.deepcopy(vars(self.world))
        except Exception as exc:           # deepcopy raises whatever the object does
            raise WorldError(f"world `{self.name}` cannot be copied for planning ({type(exc).__name__}: {exc}); "
                             f"give it save() and restore()") from None

    def restore(self, snapshot: Any) -> None:
        restore = getattr(self.world, "restore", None)
        if restore is not None:
            self._call("restore", restore, snapshot)
            return
        vars(self.world).clear()
        vars(self.world).update(copy.deepcopy(snapshot))

    def forward_model(self) -> ForwardModel:
        """The world's own forward model, else `SavedWorldModel` over save/restore."""
        own = getattr(self.world, "forward_model", None)
        if own is not None:
            return self._call("forward_model", own)
        return SavedWorldModel(self)


class ModelState:
    """A node's world in `SavedWorldModel`: a snapshot, what the network reads there, whether
    the world had ended, and the world's `key` there (None without one)."""

    __slots__ = ("snapshot", "observation", "stopped", "key")

    def __init__(self, snapshot: Any, observation: Observation, stopped: bool, key: Hashable | None):
        self.snapshot = snapshot
        self.observation = observation
        self.stopped = stopped
        self.key = key


class SavedWorldModel(ForwardModel):
    """A forward model made of the world itself: restore the parent's snapshot, run the
    behavior's `do` block for ``ticks_per_step`` ticks, save the child; `finish` puts the live
    world back as it was at the decision, so the real run never sees planning.

    A world with a ``key()`` method (a hashable summary of its state now, equal only for
    states with equal futures) enables the planner's transposition table."""

    predicts_inputs = True

    def __init__(self, world: BoundWorld):
        self.world = world
        self.ticks_per_step = world.ticks_per_step
        self.start = world.save()
        self.dirty = False
        key = getattr(world.world, "key", None)
        self.key_of = None if key is None else (lambda: world._call("key", key))

    def _here(self, snapshot: Any, observation: Observation, stopped: bool) -> ModelState:
        return ModelState(snapshot, observation, stopped, None if self.key_of is None else self.key_of())

    def initial(self) -> ModelState:
        return self._here(self.start, self.world.observe(), self.world.stop_reason() is not None)

    def predict(self, state: ModelState, behavior: int, controller: Controller) -> ModelState:
        return self.predict_running(state, (behavior,), controller)

    def predict_running(self, state: ModelState, running: tuple[int, ...], controller: Controller) -> ModelState:
        if state.stopped:
            return state
        world = self.world
        world.restore(state.snapshot)
        self.dirty = True
        observation, stopped = state.observation, False
        for _ in range(self.ticks_per_step):
            world.act(controller(observation.inputs), running[0], running)
            observation = world.observe()
            stopped = world.stop_reason() is not None
            if stopped:
                break
        return self._here(world.save(), observation, stopped)

    def finish(self) -> None:
        """Put the live world back as it was at the decision (the run loop calls this once a
        tree is built: restoring after every prediction would copy the world once more)."""
        if self.dirty:
            self.world.restore(self.start)
            self.dirty = False

    def observe(self, state: ModelState) -> Observation:
        return state.observation

    def key(self, state: ModelState) -> Hashable | None:
        return state.key
